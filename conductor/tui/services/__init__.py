"""Non-visual services of the TUI: store read models, the runner-to-UI event bridge, the analysis job."""
