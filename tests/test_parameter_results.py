"""A walking controller's `SetParameters` reply read as a command result (`ros_link.parameters_result`), on the
real rcl_interfaces messages: every parameter answered, some refused, or a reply short of one result each."""

from __future__ import annotations

from rcl_interfaces.msg import SetParametersResult
from rcl_interfaces.srv import SetParameters

from conductor.run.ros_link import parameters_result


def reply(*results: tuple[bool, str]) -> SetParameters.Response:
    return SetParameters.Response(results=[SetParametersResult(successful=ok, reason=why) for ok, why in results])


def test_every_parameter_set_is_a_success():
    result = parameters_result(["step_length", "step_count"], reply((True, ""), (True, "")).results)
    assert (result.success, result.message) == (True, "parameters set")


def test_a_refused_parameter_is_named_with_its_reason():
    result = parameters_result(["step_length", "step_count"], reply((True, ""), (False, "read-only")).results)
    assert (result.success, result.message) == (False, "step_count: read-only")


def test_a_reply_short_of_a_result_per_parameter_is_a_failure():
    result = parameters_result(["step_length", "step_count", "step_time"], reply((True, "")).results)
    assert (result.success, result.message) == (False, "1 results for 3 parameters")
