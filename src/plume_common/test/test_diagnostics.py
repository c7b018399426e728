"""The /diagnostics updater: the worst task wins, and a task that raises is an ERROR entry."""

import pytest

rclpy = pytest.importorskip('rclpy')


def test_a_raising_task_reports_error_and_the_others_still_report():
    from plume_common.diagnostics import Diagnostics, ERROR, OK, WARN, reject_task
    from plume_common.guards import RejectCounter
    context = rclpy.context.Context()
    rclpy.init(context=context)
    node = rclpy.create_node('diagnostics_test', context=context)
    try:
        diagnostics = Diagnostics(node, 'k1/test', 'sim', period=0.0)
        counter = RejectCounter()
        diagnostics.add(reject_task(counter))
        diagnostics.add(lambda: (_ for _ in ()).throw(RuntimeError('broken task')))
        status = diagnostics.status()
        assert status.level == ERROR and 'broken task' in status.message
        values = {kv.key: kv.value for kv in status.values}
        assert values['task_errors'] == '1' and values['accepted'] == '0'
        diagnostics.tasks.pop()
        for _ in range(9):
            counter.accept()
        counter.reject('range_nan')
        counter.reject('range_nan')
        assert diagnostics.status().level == WARN        # 2 of 11 rejected > 5 %
        assert diagnostics.status().level == OK          # a new period: nothing rejected
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)
