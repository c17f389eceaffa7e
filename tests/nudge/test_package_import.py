"""Under pytest, `import nudge` must be the package, not tests/nudge seen as a namespace package."""


def test_nudge_is_the_real_package():
    import nudge

    assert hasattr(nudge, "__version__"), f"nudge resolved to {list(nudge.__path__)}"
