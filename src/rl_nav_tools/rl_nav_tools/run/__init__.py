"""Running and judging training: the demo, evaluation, the stop rules, the run report,
the process launcher, bag summaries and policy export."""
