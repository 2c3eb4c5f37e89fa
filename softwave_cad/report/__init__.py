"""PNG plots and the self-contained report.html of a build."""
