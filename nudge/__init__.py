"""nudge: the contract that training and serving share.

This package holds what both halves of the system must agree on and nothing heavier: the domains'
specs (:mod:`nudge.domains`), the feedback vocabulary and its grammar (:mod:`nudge.vocab`,
:mod:`nudge.feedback`), the free-text reading (:mod:`nudge.text`), the trajectory layout and its validation
(:mod:`nudge.layout`) and the artifact manifest (:mod:`nudge.manifest`). Importing it never imports torch,
grpc or onnxruntime: the sentence encoder's runtime (:mod:`nudge.text.encoder`) loads onnxruntime only when
an encoder is built. The generated wire types live in :mod:`nudge.v1` (made from ``proto/nudge/v1``) and
are imported only by the service and clients.
"""

__version__ = "0.1.0"
