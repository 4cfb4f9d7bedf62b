"""studies — case lists reproducing SAND97-1961, the runner, analysis, reports and the CLI."""
