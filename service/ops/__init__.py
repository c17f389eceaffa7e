"""The service's process and operations concerns, apart from the engine: admission (concurrent calls,
health's own path), retention (recordings limits, crash leftovers), metrics (Prometheus), logs, auth (TLS,
tokens), workers (the ``--workers`` supervisor), placement (CPU pinning), memory (glibc's thresholds),
envflags (``NUDGE_*`` variables) and healthcheck (``python -m service.ops.healthcheck``)."""
