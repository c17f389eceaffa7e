"""The served domains, by name. A service reads what it needs of a domain from its :class:`Domain` (units,
workspace, execution), never from its name."""

from nudge.domains.base import Domain, Execution
from nudge.domains.nav2d import NAV2D
from nudge.domains.reacher import REACHER
from nudge.errors import UnknownDomain

DOMAINS: dict[str, Domain] = {d.name: d for d in (REACHER, NAV2D)}
DEFAULT_DOMAIN = REACHER.name


def get_domain(name: str) -> Domain:
    try:
        return DOMAINS[name or DEFAULT_DOMAIN]
    except KeyError:
        raise UnknownDomain(f"unknown domain {name!r}; served domains are {sorted(DOMAINS)}") from None


__all__ = ["DOMAINS", "DEFAULT_DOMAIN", "Domain", "Execution", "get_domain"]
