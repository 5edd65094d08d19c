"""Robot descriptions shipped with CBL (data only)."""
