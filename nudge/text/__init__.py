"""What training and serving agree on about free text.

* :mod:`nudge.text.rules`: the rules around the grammar (clauses, numbers, corrections, negation, the
  lexicon of direction words).
* :mod:`nudge.text.sizes`: size words, their classes and λ.
* :mod:`nudge.text.reader`: how a feedback text is read for a domain: the grammar first, then the rules
  with the sentence encoder.
* :mod:`nudge.text.encoder`: the sentence encoder's runtime (onnxruntime and ``tokenizers``, imported only
  when an encoder is built, so importing this package stays numpy-only).
* :mod:`nudge.text.manifest`: the encoder's artifacts (``artifacts/text/``) and their manifest.
"""
