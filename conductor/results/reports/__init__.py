"""Session reports: the paper's figures (normalised gait cycles with 95 % bands) and Tables I and II."""
