"""Recording of service calls as Rerun .rrd files: recorder, scene, blueprint, file streams, embedding
context and the deferred import. Importing this package imports no rerun."""
