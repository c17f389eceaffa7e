"""The served domains, by name. A service reads what it needs of a domain from its :class:`Domain` (units,
workspace, execution), never from its name.

Each domain is a package that reads spec first: ``spec`` (constants, layout, vocabulary, geometry), the
machinery that imports it (reacher: ``sim``, ``dynamics``, ``single``, ``batch``; nav2d: ``grid``), and
``domain`` (the :class:`Domain` subclass that serves it)."""

from nudge.domains.base import Domain, Execution
from nudge.domains.nav2d.domain import NAV2D
from nudge.domains.reacher.domain import REACHER
from nudge.errors import UnknownDomain

DOMAINS: dict[str, Domain] = {d.name: d for d in (REACHER, NAV2D)}
DEFAULT_DOMAIN = REACHER.name


def get_domain(name: str) -> Domain:
    try:
        return DOMAINS[name or DEFAULT_DOMAIN]
    except KeyError:
        raise UnknownDomain(f"unknown domain {name!r}; served domains are {sorted(DOMAINS)}") from None


__all__ = ["DOMAINS", "DEFAULT_DOMAIN", "NAV2D", "REACHER", "Domain", "Execution", "get_domain"]
