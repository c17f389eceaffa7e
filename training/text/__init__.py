"""The free-text reader's offline side: the sentence encoder's ONNX export, its prototypes and calibration
(``python -m training text``), and the evaluation on written phrasings (``python -m training feedback-eval``)."""
