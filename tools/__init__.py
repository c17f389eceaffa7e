"""Programs that are not the product: benchmark, soak, profiler, example maker, and the helpers they and
the tests share. Not installed; runtime packages (nudge, service, clients, training) never import it."""
