"""EUROBENCH export of a session: the pre-processed dataset and the eb_hum_bench reference PI's input layout."""
