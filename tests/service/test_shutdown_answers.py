"""At the end of the shutdown grace a call still computing is answered UNAVAILABLE with the documented
"cut off" message at once, and one still waiting for a compute thread "did not start": not a bare
CANCELLED from gRPC's own stop (20 of 200 answers were) nor an answer held until the step ends."""

from __future__ import annotations

import threading
import time

import grpc
import numpy as np

from nudge.v1 import nudge_pb2 as pb
from nudge.v1 import nudge_pb2_grpc as pb_grpc
from service.config import ServerConfig
from service.ops.admission import NOT_STARTED
from service.server import Server
from service.transport import servicer as servicer_module
from service.transport.status import SHUT_DOWN
from tests.support.rpc import example, tensor

STEP_S = 3.0
"""One step Python cannot interrupt (a long simulation step): longer than the grace and the stop together."""


def test_calls_on_the_pool_at_the_end_of_the_grace_get_the_documented_answers(artifacts, tmp_path, monkeypatch):
    started = threading.Event()

    def one_long_step(self, request, context):
        started.set()
        time.sleep(STEP_S)
        return pb.ExtrapolateResponse()

    monkeypatch.setattr(servicer_module.NudgeServicer, "Extrapolate", one_long_step)
    server = Server(ServerConfig(port=0, artifacts=artifacts, recordings=tmp_path / "rec", log_calls=False,
                                 threads=1)).start()
    channel = grpc.insecure_channel(server.address)
    nudge = pb_grpc.NudgeStub(channel)
    request = pb.ExtrapolateRequest(trajectory=tensor(np.stack([example()] * 2)), feedback="up", lambdas=[1.0],
                                    verify=True)  # heavy: on the pool
    answers: list = [None, None]

    def call(i):
        try:
            nudge.Extrapolate(request, timeout=30)
            answers[i] = ("OK", "")
        except grpc.RpcError as e:
            answers[i] = (e.code(), e.details())

    callers = [threading.Thread(target=call, args=(0,))]
    callers[0].start()
    started.wait(10)
    callers.append(threading.Thread(target=call, args=(1,)))  # waits for the one compute thread
    callers[1].start()
    time.sleep(0.3)
    t0 = time.monotonic()
    left = server.stop(0.2)
    stopped_in = time.monotonic() - t0
    for c in callers:
        c.join(10)
    channel.close()
    assert answers[0] == (grpc.StatusCode.UNAVAILABLE, SHUT_DOWN)
    assert answers[1] == (grpc.StatusCode.UNAVAILABLE, NOT_STARTED)
    assert left == 1  # the step runs on; the process exits without it
    assert stopped_in < STEP_S  # the answers did not wait for the step
