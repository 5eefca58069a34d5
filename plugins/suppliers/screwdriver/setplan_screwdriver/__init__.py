"""Component supplier plugin: a remote-controlled screwdriver with a magnetic bit."""
