"""The operator's terminal UI (Textual) over the session runner: start, pre-flight, trials, summary, results."""
