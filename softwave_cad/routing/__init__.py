"""Core routing: one continuous centreline per channel network, and its checks."""

from .checks import routing_checks
from .networks import route_networks

__all__ = ["route_networks", "routing_checks"]
