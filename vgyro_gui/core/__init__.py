"""The analysis: numpy, scipy and statsmodels only. No Qt, no file or device I/O."""
