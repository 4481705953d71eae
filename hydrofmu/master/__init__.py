"""The co-simulation master (fmpy engine and native engine), scenarios, results, plots, the
monolithic reference of the same closed loop, the paper's figures and SSP packages."""
