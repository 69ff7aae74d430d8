"""The live Groot2 view: a BT.CPP mirror of the py_trees tree behind BT.CPP's own
Groot2Publisher, read the way Groot2 reads it (ZeroMQ REQ/REP on 127.0.0.1, the request
header and the full-tree and status requests of BT.CPP's groot2_protocol.h) while a whole
office mission runs."""

from __future__ import annotations

import itertools
import random
import socket
import struct
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import py_trees
import pytest

from nava3_bt.errors import UserError
from nava3_bt.frames import Pose2D
from nava3_bt.mission.sim import SimMission, SimMissionConfig
from nava3_bt.visualisation.tree_catalogue import build_tree, walk
from nava3_bt.visualisation.tree_export import btcpp_xml

pytestmark = pytest.mark.realtime  # keeps to wall-clock time: run alone (scripts/test.sh)

pytest.importorskip("behaviortreepy", reason="behaviortreepy is a dev dependency")
zmq = pytest.importorskip("zmq", reason="pyzmq is a dev dependency")

from nava3_bt.visualisation.groot2_mirror import Groot2Mirror  # noqa: E402

IN_TEA_ROOM = Pose2D(12.0, 7.5, 1.57)  # a short mission (25 s of real time)
PROTOCOL = 2  # groot2_protocol.h kProtocolID
FULLTREE, STATUS = ord("T"), ord("S")
# BT.CPP NodeStatus values in the status buffer; the publisher sends 10 + the previous
# status when a node goes back to IDLE, which Groot2 draws faded.
IDLE, RUNNING, SUCCESS, FAILURE = 0, 1, 2, 3
PY_CODE = {
    py_trees.common.Status.INVALID: IDLE,
    py_trees.common.Status.RUNNING: RUNNING,
    py_trees.common.Status.SUCCESS: SUCCESS,
    py_trees.common.Status.FAILURE: FAILURE,
}


class Groot2Client:
    """What Groot2 does: REQ requests of a 6-byte header (protocol, type, a random id),
    multipart replies of a 22-byte header (the request's, then the tree's 16-byte id)."""

    def __init__(self, port: int, timeout_ms: int = 2000) -> None:
        self.context = zmq.Context()
        self.socket = self.context.socket(zmq.REQ)
        self.socket.setsockopt(zmq.RCVTIMEO, timeout_ms)
        self.socket.setsockopt(zmq.LINGER, 0)
        self.socket.connect(f"tcp://127.0.0.1:{port}")

    def request(self, kind: int) -> tuple[bytes, bytes]:
        """(tree id, payload) after checking the reply echoes the request."""
        unique_id = random.getrandbits(32)
        self.socket.send(struct.pack("<BBI", PROTOCOL, kind, unique_id))
        header, payload = self.socket.recv_multipart()
        assert len(header) == 22
        assert struct.unpack_from("<BBI", header) == (PROTOCOL, kind, unique_id)
        return header[6:], payload

    def statuses(self) -> dict[int, int]:
        _, payload = self.request(STATUS)
        assert len(payload) % 3 == 0
        return {
            uid: code
            for uid, code in (
                struct.unpack_from("<HB", payload, i) for i in range(0, len(payload), 3)
            )
        }

    def close(self) -> None:
        self.socket.close()
        self.context.term()


def free_port() -> int:
    """A port with the next one free too: the publisher binds both."""
    while True:
        with socket.socket() as probe:
            probe.bind(("127.0.0.1", 0))
            port = probe.getsockname()[1]
        if port < 65535:
            with socket.socket() as probe:
                try:
                    probe.bind(("127.0.0.1", port + 1))
                except OSError:
                    continue
            return port


@dataclass
class Recorded:
    """Per tick: py_trees' statuses and what the publisher reported, by node index (UID - 1)."""

    tree_xml: str = ""
    tree_ids: set[bytes] = field(default_factory=set)
    ticks: list[tuple[list[py_trees.common.Status], dict[int, int], list[int]]] = field(
        default_factory=list
    )


class Probe:
    """After the mirror's tick (it is the observer before this one), ask the publisher."""

    def __init__(self, client: Groot2Client, nodes: list, recorded: Recorded) -> None:
        self.client, self.nodes, self.recorded = client, nodes, recorded

    def on_tick(self, tick: int) -> None:
        if tick == 1:
            tree_id, payload = self.client.request(FULLTREE)
            self.recorded.tree_ids.add(tree_id)
            self.recorded.tree_xml = payload.decode()
        codes = self.client.statuses()
        # Where each memory Selector resumes (its current child), for the one disagreement.
        resumed = [
            n.children.index(n.current_child)
            if isinstance(n, py_trees.composites.Selector) and n.current_child is not None
            else -1
            for n in self.nodes
        ]
        self.recorded.ticks.append(([n.status for n in self.nodes], codes, resumed))


@pytest.fixture(scope="module")
def mission_run() -> tuple[SimMission, Recorded, object]:
    """A whole office mission that searches several waypoints (no map: the robot wanders),
    mirrored and read over ZeroMQ after every tick."""
    mission = SimMission(
        SimMissionConfig(
            world="office",
            instruction="I want a cup of coffee",
            start=IN_TEA_ROOM,
            variant="no-map",
        )
    )
    port = free_port()
    mirror = Groot2Mirror(root=mission.root, port=port)
    client = Groot2Client(port)
    recorded = Recorded()
    nodes = [info.node for info in walk(mission.root)]
    try:
        report = mission.run(observers=[mirror, Probe(client, nodes, recorded)])
        recorded.tree_ids.add(client.request(FULLTREE)[0])
    finally:
        client.close()
        mirror.close()
    return mission, recorded, report


def _agrees(status: py_trees.common.Status, code: int) -> bool:
    """A node the mirror shows `code` for agrees with py_trees' `status`: the same status;
    or BT.CPP reset a finished node to IDLE (Groot2 draws its last status faded) where
    py_trees keeps the last status or has invalidated the node (INVALID: both idle)."""
    if code >= 10:
        return code - 10 in (RUNNING, SUCCESS, FAILURE) and PY_CODE[status] in (code - 10, IDLE)
    return PY_CODE[status] == code


def test_full_tree_reply_is_our_tree(mission_run) -> None:
    mission, recorded, _ = mission_run
    assert len(recorded.tree_ids) == 1 and len(next(iter(recorded.tree_ids))) == 16
    served = ET.fromstring(recorded.tree_xml)
    ours = ET.fromstring(btcpp_xml(mission.root, ports=False))
    (served_tree,) = served.findall("BehaviorTree")
    assert served_tree.get("ID") == ours.find("BehaviorTree").get("ID") == "NavA3"
    served_nodes = list(served_tree.iter())[1:]
    our_nodes = list(ours.find("BehaviorTree").iter())[1:]
    assert [(e.tag, e.get("name")) for e in served_nodes] == [
        (e.tag, e.get("name")) for e in our_nodes
    ]
    # The UIDs the status buffer uses are our walk order: what the mirror relies on.
    assert [int(e.get("_uid")) for e in served_nodes] == list(range(1, len(our_nodes) + 1))
    served_models = {e.get("ID"): e.tag for e in served.find("TreeNodesModel")}
    for entry in ours.find("TreeNodesModel"):
        assert served_models[entry.get("ID")] == entry.tag


def test_every_mirrored_status_equals_py_trees_after_every_tick(mission_run) -> None:
    mission, recorded, report = mission_run
    assert report.success and report.ticks == len(recorded.ticks)
    nodes = [info.node for info in walk(mission.root)]
    parents = {id(c): i for i, n in enumerate(nodes) for c in n.children}
    exact = documented = 0
    disagreements = []
    for tick, (statuses, codes, resumed) in enumerate(recorded.ticks, 1):
        assert sorted(codes) == list(range(1, len(nodes) + 1))
        for index, (node, status) in enumerate(zip(nodes, statuses, strict=True)):
            code = codes[index + 1]
            if _agrees(status, code):
                exact += code in (RUNNING, SUCCESS, FAILURE)
                continue
            # The one documented disagreement (docs/debugging.md): a memory Selector that
            # resumes at a later child invalidates the children before it in py_trees;
            # BT.CPP's Fallback keeps their FAILURE until it finishes.
            parent = parents.get(id(node))
            if (
                parent is not None
                and isinstance(nodes[parent], py_trees.composites.Selector)
                and nodes[parent].memory
                and statuses[parent] == py_trees.common.Status.RUNNING
                and nodes[parent].children.index(node) < resumed[parent]
                and status == py_trees.common.Status.INVALID
                and code == FAILURE
            ):
                documented += 1
                continue
            disagreements.append((tick, node.name, status.name, code))
    assert disagreements == [], disagreements[:20]
    assert exact > 5 * len(recorded.ticks)  # the root and guards alone agree on every tick
    assert documented > 0  # the mission does search past a failed waypoint


def test_statuses_change_as_the_mission_runs(mission_run) -> None:
    mission, recorded, _ = mission_run
    names = [info.node.name for info in walk(mission.root)]
    uid = {name: names.index(name) + 1 for name in names}
    buffers = [codes for _, codes, _ in recorded.ticks]
    changes = sum(a != b for a, b in itertools.pairwise(buffers))
    # Leaf by leaf through a search of several waypoints: the statuses keep changing.
    assert changes > 10 and len({tuple(sorted(b.items())) for b in buffers}) > 10
    assert all(b[uid["NavA3"]] == RUNNING for b in buffers[:-1])
    # BT.CPP resets the root once it finished: Groot2 shows its SUCCESS faded.
    assert buffers[-1][uid["NavA3"]] == 10 + SUCCESS
    seen = {(name, b[uid[name]]) for b in buffers for name in names}
    for leaf in ("ReasonGoal", "GoToWaypoint", "PanoramicScan", "DecideContinueOrSwitch"):
        assert (leaf, RUNNING) in seen, leaf
    # A finished Fallback resets its children: the failed step shows faded FAILURE.
    assert ("Not found here", 10 + FAILURE) in seen and ("SearchLoop", RUNNING) in seen
    assert ("Approach", 10 + SUCCESS) in seen or ("Approach", SUCCESS) in seen


def test_default_port_is_btcpp_default_and_close_frees_it() -> None:
    root = build_tree("guards")
    mirror = Groot2Mirror(root=root)
    assert mirror.port == 1667
    client = Groot2Client(1667)
    try:
        _, payload = client.request(FULLTREE)
        assert '<EStopGuard name="EStopGuard"' in payload.decode()
        mirror.close()
        late = Groot2Client(1667, timeout_ms=500)
        try:
            with pytest.raises(zmq.Again):  # nobody answers any more
                late.request(STATUS)
        finally:
            late.close()
        with Groot2Mirror(root=root) as again:  # the port is free again
            assert again.port == 1667
    finally:
        client.close()
        mirror.close()


def test_a_port_in_use_is_a_user_error() -> None:
    port = free_port()
    root = build_tree("guards")
    with Groot2Mirror(root=root, port=port), pytest.raises(UserError, match=str(port)):
        Groot2Mirror(root=root, port=port)


def test_missing_bindings_say_how_to_install(monkeypatch) -> None:
    monkeypatch.setitem(sys.modules, "behaviortreepy", None)  # as if not installed
    with pytest.raises(UserError, match="pip install behaviortreepy"):
        Groot2Mirror(root=build_tree("guards"))
