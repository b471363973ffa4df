"""SDL's event queue as the app reads it: the stamping event pump, and pad input turned into control and menu
events. Above ``game.input`` (which stays free of pygame's event and window modules)."""
