"""Files: reading and validating recordings, the crash-safe recorder, sessions."""
