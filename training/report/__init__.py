"""What the pipeline writes for people: ``docs/results.md`` (:mod:`training.report.results`) and its
figures (:mod:`training.report.figures`)."""
