"""Helpers the tests share (imported as ``tests.support``; pyproject puts the repository root on the path)."""
