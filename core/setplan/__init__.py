"""setplan kernel."""
__version__ = "0.1.0"
