"""Lean lockstep nodes: dropping the default QoS event handlers keeps the node working."""

from __future__ import annotations

import time

import rclpy
from entry_dynamics.ros.node_support import drop_qos_event_handlers, lean_node_options
from entry_dynamics.ros.qos import SIM_QOS
from rclpy.context import Context
from rclpy.event_handler import EventHandler
from rclpy.executors import SingleThreadedExecutor
from std_msgs.msg import String


def test_dropped_handlers_leave_a_working_node_that_destroys_cleanly() -> None:
    context = Context()
    rclpy.init(context=context)
    executor = SingleThreadedExecutor(context=context)
    try:
        node = rclpy.create_node("lean_test", context=context, **lean_node_options())
        assert not list(node.services)  # no parameter or type description services
        got: list[str] = []
        pub = node.create_publisher(String, "/lean_test", SIM_QOS)
        node.create_subscription(String, "/lean_test", lambda m: got.append(m.data), SIM_QOS)
        before = sum(isinstance(w, EventHandler) for w in node.waitables)
        assert before > 0  # rclpy's defaults: one per publisher and subscription at least
        assert drop_qos_event_handlers(node) == before
        assert not any(isinstance(w, EventHandler) for w in node.waitables)
        assert drop_qos_event_handlers(node) == 0  # idempotent
        executor.add_node(node)
        deadline = time.monotonic() + 10.0
        while not got and time.monotonic() < deadline:
            pub.publish(String(data="ping"))
            executor.spin_once(timeout_sec=0.05)
        assert got and got[0] == "ping"
        executor.remove_node(node)
        node.destroy_node()  # must not trip over the removed handlers
    finally:
        executor.shutdown()
        rclpy.shutdown(context=context)
