"""Prometheus metrics: requests and latency by method and code, verification outcomes, recordings bytes.

Off unless ``--metrics-port`` is set. One process serves ``http://HOST:PORT/metrics`` itself; under a
supervisor (``--workers`` > 1) each worker writes its samples to files in ``PROMETHEUS_MULTIPROC_DIR`` (the
supervisor sets it) and the supervisor alone serves them, summed over workers, on the metrics port
(prometheus_client's multiprocess mode).

Series:

* ``nudge_requests_total{method, code}``: finished unary calls;
* ``nudge_request_seconds{method, code}``: handler latency (histogram);
* ``nudge_verifications_total{domain, result}``: result is "passed" or "failed", so the pass rate is
  ``rate(...{result="passed"}) / rate(...)``;
* ``nudge_recordings_bytes``: bytes of .rrd files in the recordings directory, measured at each scrape.
"""

from __future__ import annotations

import os
from pathlib import Path

import prometheus_client as prom
from prometheus_client import multiprocess
from prometheus_client.core import GaugeMetricFamily

from service.config import ServerConfig

MULTIPROC_ENV = "PROMETHEUS_MULTIPROC_DIR"
BUCKETS = (0.0005, 0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.25, 1.0, 5.0)
"""Seconds: the floor of a loopback call is ~0.5 ms, a verified Extrapolate of 64 λ tens of ms."""


class RecordingsBytes:
    """A collector: the recordings directory's .rrd bytes, summed when scraped (no work per call)."""

    def __init__(self, directory: Path):
        self.directory = Path(directory)

    def collect(self):
        total = 0
        try:
            with os.scandir(self.directory) as entries:
                for e in entries:
                    if e.name.endswith(".rrd") and e.is_file(follow_symlinks=False):
                        total += e.stat(follow_symlinks=False).st_size
        except OSError:
            pass  # not created yet: 0 bytes
        yield GaugeMetricFamily("nudge_recordings_bytes", "Bytes of .rrd recordings on disk", value=total)


class Metrics:
    """This process's series (see the module docstring) and, unless a supervisor serves them, the HTTP port."""

    def __init__(self, config: ServerConfig, registry: prom.CollectorRegistry | None = None):
        self.config = config
        self.registry = prom.CollectorRegistry() if registry is None else registry
        self.requests = prom.Counter("nudge_requests", "Finished unary calls", ("method", "code"),
                                     registry=self.registry)
        self.latency = prom.Histogram("nudge_request_seconds", "Handler latency", ("method", "code"),
                                      buckets=BUCKETS, registry=self.registry)
        self.verifications = prom.Counter("nudge_verifications", "Verifications by outcome", ("domain", "result"),
                                          registry=self.registry)
        # (method, code) -> (counter child, histogram child): labels() takes a lock and builds a key each time
        self._children: dict[tuple[str, str], tuple] = {}
        self._http = None

    def observe(self, method: str, code: str, seconds: float) -> None:
        children = self._children.get((method, code))
        if children is None:
            children = self._children[(method, code)] = (self.requests.labels(method, code),
                                                         self.latency.labels(method, code))
        children[0].inc()
        children[1].observe(seconds)

    def verified(self, domain: str, passed: bool) -> None:
        self.verifications.labels(domain, "passed" if passed else "failed").inc()

    def finisher(self, full_method: str):
        """The callback ``service.transport.pipeline`` tells of each finished call of ``full_method``."""
        method, observe = full_method.rsplit("/", 1)[-1], self.observe  # the label: "Adjust", "Check"
        return lambda request, code, seconds: observe(method, code.name, seconds)

    def serve(self, recorder=None) -> None:
        """Open the HTTP port (a single process only; a supervisor's worker leaves it to the supervisor)."""
        if os.environ.get(MULTIPROC_ENV) or not self.config.metrics_port:
            return
        self.registry.register(RecordingsBytes(self.config.recordings))
        self._http, _ = prom.start_http_server(self.config.metrics_port, addr=self.config.host,
                                               registry=self.registry)

    def close(self) -> None:
        if self._http is not None:
            self._http.shutdown()
            self._http = None


def for_server(config: ServerConfig) -> Metrics | None:
    """The server's metrics: None when off. A supervisor's worker writes to the shared directory's files
    (prometheus_client picks multiprocess values from the environment), into the default registry."""
    if os.environ.get(MULTIPROC_ENV):
        return Metrics(config, prom.REGISTRY)
    return Metrics(config) if config.metrics_port else None


def serve_workers(config: ServerConfig, directory: Path):
    """The supervisor's endpoint: every worker's files in ``directory`` summed, plus recordings bytes.
    Returns the HTTP server (``shutdown()`` to stop)."""
    registry = prom.CollectorRegistry()
    multiprocess.MultiProcessCollector(registry, path=str(directory))
    registry.register(RecordingsBytes(config.recordings))
    http, _ = prom.start_http_server(config.metrics_port, addr=config.host, registry=registry)
    return http
