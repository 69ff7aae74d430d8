"""A live Groot2 view of a running py_trees mission through BehaviorTree.CPP's own publisher.

Groot2 talks only to BT.CPP's `Groot2Publisher`, which publishes a BT.CPP tree. So we keep a
mirror: the compact export (without ports) loaded in BT.CPP v4 through the `behaviortreepy`
bindings, ticked once after every py_trees tick. Each mirrored leaf (and our own decorator,
SearchLoop) returns the status its py_trees counterpart has just reached; BT.CPP's built-in
composites and decorators work out their own status from those, as BT.CPP would. The mirror
never runs a behaviour and holds no blackboard values: Groot2 sees statuses only.
"""

from __future__ import annotations

import time
from typing import Any

import py_trees

from nava3_bt.errors import UserError
from nava3_bt.visualisation.tree_catalogue import walk
from nava3_bt.visualisation.tree_export import btcpp_tag, btcpp_xml, is_custom

# BT.CPP's publisher sets its "serving" flag in its server thread, not in its constructor:
# destroyed before that thread ran, it waits for it forever. Threads start in microseconds;
# close() lets a publisher live at least this long.
PUBLISHER_START_S = 0.2
DEFAULT_PORT = 1667  # BT.CPP's Groot2Publisher default; Groot2 connects there unless told
INSTALL_HINT = "pip install behaviortreepy (or pip install -e '.[dev]')"

Status = py_trees.common.Status


def _import_bindings() -> Any:
    try:
        import behaviortreepy
    except ImportError:
        raise UserError(
            f"the Groot2 view needs BehaviorTree.CPP's Python bindings: {INSTALL_HINT}"
        ) from None
    if not behaviortreepy.GROOT2_AVAILABLE:
        raise UserError(
            f"this behaviortreepy build has no Groot2Publisher: reinstall it ({INSTALL_HINT})"
        )
    return behaviortreepy


class Groot2Mirror:
    """A TickObserver that mirrors the py_trees tree into BT.CPP and serves it to Groot2 on
    `port` (ZeroMQ; BT.CPP's publisher also binds `port + 1`)."""

    def __init__(
        self,
        *,
        root: py_trees.behaviour.Behaviour,
        port: int = DEFAULT_PORT,
        tree_id: str = "NavA3",
    ) -> None:
        bt = _import_bindings()
        self.port = port
        # BT.CPP numbers nodes (UIDs 1, 2, ...) in document order, which is our walk order.
        self._nodes = [info.node for info in walk(root)]
        self._checked: set[int] = set()
        self._error: Exception | None = None
        to_bt = {
            Status.SUCCESS: bt.NodeStatus.SUCCESS,
            Status.FAILURE: bt.NodeStatus.FAILURE,
            Status.RUNNING: bt.NodeStatus.RUNNING,
            # BT.CPP forbids a tick returning IDLE. A mirrored node that py_trees did not
            # run this tick but BT.CPP does is a disagreement: SKIPPED shows it as one.
            Status.INVALID: bt.NodeStatus.SKIPPED,
        }
        self._to_bt = to_bt

        factory = bt.BehaviorTreeFactory()
        registered: set[str] = set()
        for node in self._nodes:
            type_name = type(node).__name__
            if not is_custom(node) or type_name in registered:
                continue
            registered.add(type_name)
            tag = btcpp_tag(node)
            if tag == "Decorator":
                factory.register_simple_decorator(type_name, self._decorator_tick)
            elif tag == "Condition":
                factory.register_simple_condition(type_name, self._leaf_tick)
            else:
                # Stateful: a BT.CPP sync action may not return RUNNING.
                factory.register_simple_stateful_action(
                    type_name, self._leaf_tick, self._leaf_tick, self._leaf_halted
                )
        try:
            self._tree = factory.create_tree_from_text(btcpp_xml(root, tree_id, ports=False))
        except RuntimeError as error:  # a tree BT.CPP refuses is our export's bug
            raise RuntimeError(f"BT.CPP refused the mirror tree: {error}") from error
        try:
            self._publisher = bt.Groot2Publisher(self._tree, port)
            self._started = time.monotonic()
        except RuntimeError as error:
            raise UserError(
                f"cannot publish for Groot2 on port {port} (and {port + 1}): {error}"
            ) from None

    def _counterpart(self, node: Any) -> py_trees.behaviour.Behaviour:
        uid = node.uid()
        counterpart = self._nodes[uid - 1]
        if uid not in self._checked:  # once per node: UIDs and walk order must agree
            if node.name() != counterpart.name:
                raise RuntimeError(
                    f"BT.CPP node {uid} is {node.name()!r}, ours {counterpart.name!r}"
                )
            self._checked.add(uid)
        return counterpart

    def _status_of(self, node: Any) -> Any:
        try:
            return self._to_bt[self._counterpart(node).status]
        except Exception as error:
            # The bindings print an exception raised in a callback and carry on with
            # FAILURE: keep it, so on_tick raises it instead.
            self._error = self._error or error
            raise

    def _leaf_tick(self, node: Any) -> Any:
        return self._status_of(node)

    def _leaf_halted(self, node: Any) -> None:
        pass  # nothing runs in the mirror: halting a mirrored leaf stops nothing

    def _decorator_tick(self, _child_status: Any, node: Any) -> Any:
        # Our decorators' logic (SearchLoop) is Python: report what it decided.
        return self._status_of(node)

    def on_tick(self, tick: int) -> None:
        if self._publisher is None:
            return
        self._tree.tick_exactly_once()
        if self._error is not None:
            raise self._error

    def close(self) -> None:
        """Stop the publisher (its thread and sockets) and free the port."""
        publisher, self._publisher = getattr(self, "_publisher", None), None
        if publisher is not None:
            time.sleep(max(0.0, self._started + PUBLISHER_START_S - time.monotonic()))
            del publisher  # the binding's destructor joins the server thread, unbinds

    def __enter__(self) -> Groot2Mirror:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()
