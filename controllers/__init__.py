"""Controllers for mm-dyn robots: callables ``(t, q, v) -> tau`` for :func:`mm_dyn.simulate`."""

__all__: list[str] = []
