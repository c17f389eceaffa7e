"""Evaluations beyond the validation metrics: the paper's (:mod:`training.evaluate.paper`)."""
