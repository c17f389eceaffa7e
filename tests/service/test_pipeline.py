"""service.transport.pipeline in process, on an event loop of the test's own: where a call runs, what it
answers, what the finishers hear, and that admission counts an offloaded call until it returned.
(The same paths over a real socket: test_rpcs, ops/test_admission, test_transport_security.)"""

from __future__ import annotations

import asyncio
import threading

import grpc
import pytest

from nudge.errors import InvalidInput
from nudge.v1 import nudge_pb2 as pb
from service.ops.admission import Admission
from service.ops.auth import TokenCheck
from service.transport.pipeline import Pipeline
from service.transport.servicer import LIGHT_BATCH, is_heavy


class Aborted(Exception):
    pass


class Context:
    """The part of grpc.aio.ServicerContext the pipeline uses."""

    def __init__(self, metadata=()):
        self.metadata = metadata

    async def abort(self, code, details):
        raise Aborted(code, details)

    def time_remaining(self):
        return 10.0

    def invocation_metadata(self):
        return self.metadata

    def cancelled(self):
        return False


def tensor(*shape) -> pb.Tensor:
    return pb.Tensor(shape=list(shape), dtype=pb.DTYPE_FLOAT32)


@pytest.mark.parametrize("method, request_, heavy", [
    ("Adjust", pb.AdjustRequest(trajectory=tensor(51, 4), feedback="up"), False),
    ("Adjust", pb.AdjustRequest(trajectory=tensor(51, 4), feedback="up", verify=True), False),  # one tracking
    ("Adjust", pb.AdjustRequest(trajectory=tensor(2, 51, 4), feedback="up", verify=True), True),
    ("Adjust", pb.AdjustRequest(trajectory=tensor(51, 4), feedback="up", record=True), True),
    ("Adjust", pb.AdjustRequest(trajectory=tensor(LIGHT_BATCH, 51, 4), feedback="up"), False),
    ("Adjust", pb.AdjustRequest(trajectory=tensor(LIGHT_BATCH + 1, 51, 4), feedback="up"), True),
    ("Adjust", pb.AdjustRequest(trajectory=tensor(2, 51, 4), feedbacks=["up", "down"]), True),
    ("Encode", pb.EncodeRequest(feedbacks=["up", "down"]), True),
    ("Encode", pb.EncodeRequest(feedback="up"), False),
    ("Describe", pb.DescribeRequest(before=tensor(51, 4), after=tensor(LIGHT_BATCH + 1, 51, 4)), True),
    ("Extrapolate", pb.ExtrapolateRequest(trajectory=tensor(51, 4), lambdas=[1.0] * 64), False),
    ("Extrapolate", pb.ExtrapolateRequest(trajectory=tensor(51, 4), verify=True), True),
    ("Info", pb.InfoRequest(), False),
    ("Echo", pb.EchoRequest(), False),
])
def test_which_calls_go_to_the_compute_pool(method, request_, heavy):
    assert is_heavy(method, request_) is heavy


def test_record_all_sends_every_recorded_method_to_the_pool():
    assert is_heavy("Describe", pb.DescribeRequest(before=tensor(51, 4), after=tensor(51, 4)), record_all=True)
    assert not is_heavy("Encode", pb.EncodeRequest(feedback="up"), record_all=True)  # Encode never records


def run_pipeline(behaviour, heavy: bool, token: str = "", metadata=()):
    """One unary call of ``behaviour`` through a Pipeline -> (outcome, the finishers' codes, admission)."""
    admission = Admission(max_calls=2, threads=1)
    heard = []
    pipeline = Pipeline(admission, heavy=lambda method, request: heavy, stopping=threading.Event(),
                        token=TokenCheck(token) if token else None,
                        finishers=(lambda method: lambda request, code, seconds: heard.append(code),))
    handler = pipeline.wrap("/nudge.v1.Nudge/Adjust", grpc.unary_unary_rpc_method_handler(behaviour))

    async def call():
        try:
            return await handler.unary_unary(pb.AdjustRequest(), Context(metadata))
        except Aborted as e:
            return e.args

    try:
        return asyncio.run(call()), heard, admission
    finally:
        admission.shutdown()


@pytest.mark.parametrize("heavy, where", [(False, "loop"), (True, "nudge-compute")])
def test_light_calls_run_on_the_loop_heavy_ones_on_the_pool(heavy, where):
    loop_thread = []

    def behaviour(request, context):
        return threading.current_thread().name

    async def main():
        loop_thread.append(threading.current_thread().name)

    asyncio.run(main())
    out, heard, admission = run_pipeline(behaviour, heavy)
    assert (out == loop_thread[0]) if where == "loop" else out.startswith(where)
    assert heard == [grpc.StatusCode.OK] and admission.in_flight == 0


@pytest.mark.parametrize("heavy", [False, True])
def test_errors_leave_as_status_codes_and_the_finishers_hear_them(heavy):
    def bad_input(request, context):
        raise InvalidInput("trajectory has shape [3]; expected [51, 4]")

    out, heard, admission = run_pipeline(bad_input, heavy)
    assert out == (grpc.StatusCode.INVALID_ARGUMENT, "trajectory has shape [3]; expected [51, 4]")
    assert heard == [grpc.StatusCode.INVALID_ARGUMENT] and admission.in_flight == 0

    def bug(request, context):
        raise ZeroDivisionError("a bug")

    out, heard, _ = run_pipeline(bug, heavy)
    assert out[0] == grpc.StatusCode.INTERNAL and "a bug" not in out[1] and "server log" in out[1]


def test_a_call_without_the_token_is_refused_before_admission():
    ran = []
    out, heard, admission = run_pipeline(lambda request, context: ran.append(1), False, token="s3cret")
    assert out[0] == grpc.StatusCode.UNAUTHENTICATED and not ran and heard == [grpc.StatusCode.UNAUTHENTICATED]
    out, _, _ = run_pipeline(lambda request, context: "ran", False, token="s3cret",
                             metadata=(("authorization", "Bearer s3cret"),))
    assert out == "ran"


def test_an_offloaded_call_stays_counted_until_it_returned_even_when_its_handler_is_cancelled():
    """The shutdown waits for admission's count before it closes the recorder: a cancelled handler must not
    free the place of work still running on the pool."""
    admission = Admission(max_calls=2, threads=1)
    pipeline = Pipeline(admission, heavy=lambda method, request: True, stopping=threading.Event())
    started, release = threading.Event(), threading.Event()

    def slow(request, context):
        started.set()
        release.wait(10)
        return "done"

    handler = pipeline.wrap("/nudge.v1.Nudge/Adjust", grpc.unary_unary_rpc_method_handler(slow))

    async def scenario():
        task = asyncio.ensure_future(handler.unary_unary(pb.AdjustRequest(), Context()))
        while not started.is_set():
            await asyncio.sleep(0.005)
        task.cancel()
        with pytest.raises(asyncio.CancelledError):
            await task
        assert admission.in_flight == 1  # still computing on the pool
        release.set()

    asyncio.run(scenario())
    assert admission.wait_idle(5) == 0
    admission.shutdown()
