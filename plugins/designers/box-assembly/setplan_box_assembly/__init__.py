"""Product designer plugin: a box, a lid and N screws, modelled product-centric (level L0)."""
