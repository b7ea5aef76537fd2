"""ps14: an emulator for Direct3D pixel shader 1.4."""
