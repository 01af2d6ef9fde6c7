"""Live acquisition: wire formats, the pyserial reader thread, the ring buffer, the simulated device."""
