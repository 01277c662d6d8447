"""The reproduction of Meyer et al. (2010): the design of its runs, Table 1, Figs 2-7, the
validation report, and the calibration of the constants the paper leaves open."""
