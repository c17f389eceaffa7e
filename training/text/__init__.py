"""The free-text reader's offline side: the sentence encoder's ONNX export, its prototypes and calibration
(``python -m training text``), and the written phrasings they are calibrated on (the evaluation on them runs
the served engine: ``python -m tools.feedback_eval``)."""
