#!/bin/sh
# Removes from a serving venv what serving never loads, then proves the rest still imports. Run by
# deploy/Dockerfile's build stage: SITE=/opt/nudge/lib/python3.11/site-packages sh deploy/prune.sh
# What goes, and why it is never needed (the smoke test, bash deploy/image.sh smoke, runs the real paths):
#   pip, setuptools        nothing installs at run time
#   rerun_cli/rerun        Rerun's viewer (280 MB): the server writes .rrd files, callers view them
#   pyarrow flight, s3     Arrow Flight RPC and the S3 filesystem (55 MB): leaf libraries nothing else
#                          links; rerun's recordings use arrow's core, compute and dataset only
#   pyarrow include/ src/ tests/ *.pyx *.pxd   headers, sources and tests for building against pyarrow
#   hf_xet                 huggingface_hub's download accelerator: the tokenizer is a file, never fetched
# and the debug symbols of Rerun's, MuJoCo's and pyarrow's libraries (strip keeps what linking needs).
set -eu
: "${SITE:?set SITE to the venv's site-packages}"
VENV=${SITE%/lib/*}
"$VENV/bin/python" -m pip uninstall -y -q pip setuptools
rm -f "$SITE/rerun_cli/rerun"
A="$SITE/pyarrow"
rm -rf "$A"/libarrow_flight.so* "$A"/libarrow_python_flight.so* "$A"/_flight.* "$A"/flight.py \
  "$A"/libarrow_s3.so* "$A"/_s3fs.* "$A/include" "$A/src" "$A/tests" "$SITE/hf_xet"
find "$A" -name '*.pyx' -delete -o -name '*.pxd' -delete
strip --strip-unneeded "$SITE"/rerun_bindings/*.so "$SITE"/mujoco/libmujoco.so.* "$A"/*.so*
# outside any source tree (a nudge/ there has no built C extension and would shadow the installed one)
cd /
"$VENV/bin/python" -c 'import nudge.domains.reacher._kernel, service.server, service.recording.recorder, rerun, pyarrow.compute, pyarrow.dataset, onnxruntime, mujoco, tokenizers, prometheus_client, uvloop'
