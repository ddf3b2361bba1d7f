"""RudderLab backend: ship physics (``backend.ships``) and the REST service (``backend.api``)."""

__version__ = "0.1.0"
