"""The rosbridge v2 server on the loopback: raw WebSocket clients and roslibpy's asyncio transport."""

from __future__ import annotations

import json
import logging
import socket
import threading
import time
from collections.abc import Iterator
from typing import Any

import pytest

from finder.errors import FinderError
from tests.twin.ros.raw_client import RawClient, wait_until
from twin.ros.bridge_protocol import SERVICE_REFUSAL
from twin.ros.rosbridge_server import RosbridgeServer

STRING = "std_msgs/String"


@pytest.fixture
def server() -> Iterator[RosbridgeServer]:
    with RosbridgeServer(port=0) as bridge:
        yield bridge


def _data(messages: list[dict[str, Any]]) -> list[str]:
    return [m["msg"]["data"] for m in messages if m["op"] == "publish"]


def test_binds_loopback_and_picks_a_free_port(server: RosbridgeServer) -> None:
    assert server.host == "127.0.0.1" and server.port > 0
    assert server.url == f"ws://127.0.0.1:{server.port}"
    with pytest.raises(FinderError, match="cannot listen"), RosbridgeServer(port=server.port):
        pass


def test_server_publish_reaches_subscribers_and_client_publish_reaches_callbacks(server: RosbridgeServer) -> None:
    received: list[dict[str, Any]] = []
    server.on_message("/cmd", received.append)
    with RawClient(server.port) as a, RawClient(server.port) as b:
        a.subscribe("/chatter", type=STRING, id="s1")
        b.subscribe("cmd")  # relative: the root namespace
        wait_until(lambda: server.subscriber_count("/chatter") == 1 and server.subscriber_count("/cmd") == 1)
        server.publish("/chatter", STRING, {"data": "hello"})
        assert a.recv() == {"op": "publish", "topic": "/chatter", "msg": {"data": "hello"}}
        a.send({"op": "advertise", "topic": "/cmd", "type": STRING})
        a.send({"op": "publish", "topic": "/cmd", "msg": {"data": "go"}})
        assert b.recv()["msg"] == {"data": "go"}  # delivered to the other subscribed client
        wait_until(lambda: received == [{"data": "go"}], what="the server's callback")
        assert server.client_count == 2
    wait_until(lambda: server.client_count == 0, what="the clients to leave")
    assert server.subscriber_count("/chatter") == 0


def test_throttle_rate_spaces_messages_and_ends_on_the_newest(server: RosbridgeServer) -> None:
    with RawClient(server.port) as client:
        client.subscribe("/fast", throttle_rate=200)
        wait_until(lambda: server.subscriber_count("/fast") == 1)
        start, sent = time.monotonic(), 0
        while time.monotonic() - start < 0.5:
            server.publish("/fast", STRING, {"data": str(sent)})
            sent += 1
            time.sleep(0.01)
        got = _data(client.recv_all(quiet_s=0.5))
    assert sent >= 10
    assert 2 <= len(got) <= 5  # one per 200 ms over ~0.5 s, plus the first and the newest
    assert got[-1] == str(sent - 1) and got == sorted(got, key=int)


def test_queue_length_keeps_the_newest_and_drops_the_oldest(server: RosbridgeServer) -> None:
    with RawClient(server.port) as client:
        client.subscribe("/burst", throttle_rate=300, queue_length=2)
        wait_until(lambda: server.subscriber_count("/burst") == 1)
        for i in range(10):
            server.publish("/burst", STRING, {"data": str(i)})
        got = _data(client.recv_all(quiet_s=0.6))
    assert got[-2:] == ["8", "9"] and len(got) <= 4  # perhaps "0" (sent before the burst piled up), one more if slow
    assert got == sorted(got, key=int)


def test_latched_topic_reaches_a_late_subscriber(server: RosbridgeServer) -> None:
    server.advertise("/tf_static", "tf2_msgs/TFMessage", latch=True)
    server.publish("/tf_static", "tf2_msgs/TFMessage", {"transforms": [1]})
    server.publish("/tf_static", "tf2_msgs/TFMessage", {"transforms": [2]})
    time.sleep(0.05)
    with RawClient(server.port) as client:
        client.subscribe("/tf_static")
        assert client.recv()["msg"] == {"transforms": [2]}
        assert client.recv_all(quiet_s=0.2) == []


def test_unadvertise_drops_the_clients_latched_message_and_frees_the_type(server: RosbridgeServer) -> None:
    with RawClient(server.port) as a:
        a.send({"op": "advertise", "topic": "/map", "type": "nav_msgs/OccupancyGrid", "latch": True})
        a.send({"op": "publish", "topic": "/map", "msg": {"data": "m1"}})
        time.sleep(0.1)
        with RawClient(server.port) as b:
            b.subscribe("/map")
            assert b.recv()["msg"] == {"data": "m1"}
        a.send({"op": "unadvertise", "topic": "/map"})
        a.send({"op": "unadvertise", "topic": "/never"})  # a warning, dropped
        time.sleep(0.1)
        with RawClient(server.port) as c:
            c.subscribe("/map")
            assert c.recv_all(quiet_s=0.3) == []
            c.send({"op": "advertise", "topic": "/map", "type": STRING})  # the old type went with its publisher
            c.send({"op": "publish", "topic": "/map", "msg": {"data": "m2"}})
            assert c.recv()["msg"] == {"data": "m2"}  # the sender gets its own message, as in ROS


def test_unsubscribe_stops_delivery(server: RosbridgeServer) -> None:
    with RawClient(server.port) as client:
        client.subscribe("/a", id="x")
        client.subscribe("/a", id="y")
        wait_until(lambda: server.subscriber_count("/a") == 1)
        server.publish("/a", STRING, {"data": "1"})
        assert _data(client.recv_all(quiet_s=0.2)) == ["1"]  # once, however many ids
        client.send({"op": "unsubscribe", "topic": "/a", "id": "x"})
        client.send({"op": "unsubscribe", "topic": "/a", "id": "y"})
        wait_until(lambda: server.subscriber_count("/a") == 0)
        server.publish("/a", STRING, {"data": "2"})
        assert client.recv_all(quiet_s=0.2) == []


BAD_INPUT: list[str | bytes | dict[str, Any]] = [
    "not json {", "[1, 2]", '"a string"', {"op": 5}, {"no_op": True}, {"op": "bogus"},
    {"op": "subscribe"}, {"op": "subscribe", "topic": ""}, {"op": "subscribe", "topic": "/t", "throttle_rate": -1},
    {"op": "subscribe", "topic": "/t", "queue_length": "many"},
    {"op": "subscribe", "topic": "/t", "compression": "cbor"},
    {"op": "publish", "topic": "/t", "msg": "not an object"}, {"op": "publish", "msg": {}},
    {"op": "advertise", "topic": "/t"}, {"op": "unsubscribe", "topic": "/nothing"},
    {"op": "set_level", "level": "loud"},
    {"op": "advertise_service", "service": "/s", "type": "std_srvs/Trigger"}, "[" * 100_000, b"\x00\x01binary",
]


def test_malformed_input_is_ignored_and_the_server_keeps_serving(server: RosbridgeServer) -> None:
    with RawClient(server.port) as client:
        for bad in BAD_INPUT:
            client.send(bad)
        assert client.recv_all(quiet_s=0.2) == []  # no status unless asked for
        client.subscribe("/t")
        wait_until(lambda: server.subscriber_count("/t") == 1)
        server.publish("/t", STRING, {"data": "still here"})
        assert _data(client.recv_all(quiet_s=0.2)) == ["still here"]
        client.send({"op": "set_level", "level": "error"})
        client.send({"op": "bogus", "id": "b1"})
        status = client.recv()
        assert status["op"] == "status" and status["level"] == "error" and status["id"] == "b1"
        assert "unknown op" in status["msg"]
        client.send({"op": "unadvertise", "topic": "/never"})  # a warning: below the level asked for
        assert client.recv_all(quiet_s=0.2) == []


def test_call_service_is_answered_false(server: RosbridgeServer) -> None:
    with RawClient(server.port) as client:
        client.send({"op": "call_service", "id": "c1", "service": "/rosapi/topics", "args": {}})
        reply = client.recv()
    assert reply == {"op": "service_response", "service": "/rosapi/topics", "values": SERVICE_REFUSAL,
                     "result": False, "id": "c1"}


@pytest.mark.slow
def test_a_client_dropping_mid_send_leaves_the_others_served(server: RosbridgeServer) -> None:
    big = {"data": "x" * 2_000_000}
    with RawClient(server.port) as steady:
        steady.subscribe("/big")
        dropper = RawClient(server.port)
        dropper.subscribe("/big")
        wait_until(lambda: server.subscriber_count("/big") == 2)
        for _ in range(3):
            server.publish("/big", STRING, big)
        dropper.connection.socket.shutdown(socket.SHUT_RDWR)  # gone without a closing handshake
        dropper.connection.socket.close()
        for _ in range(3):
            server.publish("/big", STRING, big)
        wait_until(lambda: server.client_count == 1, what="the dropped client to be noticed")
        got = steady.recv_all(quiet_s=0.5)
        assert 1 <= len(got) <= 6 and all(len(m["msg"]["data"]) == 2_000_000 for m in got)
        server.publish("/big", STRING, {"data": "small"})
        assert _data(steady.recv_all(quiet_s=0.3))[-1] == "small"


def test_publish_from_many_threads_keeps_each_threads_order(server: RosbridgeServer) -> None:
    with RawClient(server.port) as client:
        client.subscribe("/t", queue_length=1000)
        wait_until(lambda: server.subscriber_count("/t") == 1)

        def publish(name: str) -> None:
            for i in range(50):
                server.publish("/t", STRING, {"data": f"{name}{i}"})

        threads = [threading.Thread(target=publish, args=(n,)) for n in "ab"]
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join(5)
        got = _data(client.recv_all(quiet_s=0.3))
    for name in "ab":
        assert [int(d[1:]) for d in got if d[0] == name] == list(range(50))


# -- roslibpy, the client the method uses ---------------------------------------------------------------
roslibpy = pytest.importorskip("roslibpy")


@pytest.fixture
def ros(server: RosbridgeServer) -> Iterator[Any]:
    client = roslibpy.Ros("127.0.0.1", server.port, transport="asyncio")
    client.run(timeout=5)
    yield client
    client.close()  # not terminate(): the asyncio transport's loop is shared by the process


def test_roslibpy_subscribes_publishes_and_gets_a_failed_service_call(server: RosbridgeServer, ros: Any) -> None:
    got: list[dict[str, Any]] = []
    server.on_message("/finder/status", got.append)
    odom = roslibpy.Topic(ros, "/odom", "nav_msgs/Odometry")
    heard: list[dict[str, Any]] = []
    odom.subscribe(heard.append)
    wait_until(lambda: server.subscriber_count("/odom") == 1)
    for i in range(3):
        server.publish("/odom", "nav_msgs/Odometry", {"header": {"seq": i}})
    wait_until(lambda: len(heard) == 3, what="roslibpy's callback")
    assert [m["header"]["seq"] for m in heard] == [0, 1, 2]
    status = roslibpy.Topic(ros, "/finder/status", STRING)
    status.publish(roslibpy.Message({"data": json.dumps({"done": True})}))
    wait_until(lambda: got == [{"data": '{"done": true}'}], what="the server's callback")
    with pytest.raises(roslibpy.core.ServiceException, match="topics only"):
        roslibpy.Service(ros, "/rosapi/topics", "rosapi/Topics").call(roslibpy.ServiceRequest(), timeout=5)
    odom.unsubscribe()
    wait_until(lambda: server.subscriber_count("/odom") == 0)


def test_messages_on_several_topics_arrive_in_publication_order(server: RosbridgeServer) -> None:
    topics = ["/odom", "/camera/rgb/image_raw", "/camera/depth_registered/image_raw", "/clock"]
    with RawClient(server.port) as client:
        for topic in topics:
            client.subscribe(topic)
        wait_until(lambda: all(server.subscriber_count(t) == 1 for t in topics))
        for step in range(5):
            for topic in topics:
                server.publish(topic, STRING, {"data": f"{step}{topic}"})
        got = client.recv_all(quiet_s=0.3)
    assert [g["msg"]["data"] for g in got] == [f"{step}{topic}" for step in range(5) for topic in topics]


def test_the_pacer_warns_once_when_the_twin_cannot_keep_up(caplog: pytest.LogCaptureFixture) -> None:
    from twin.ros.pacing import Pacer

    pacer, stop = Pacer(0.01, 1.0, check_after_s=0.1), threading.Event()
    with caplog.at_level(logging.WARNING, logger="twin.ros.pacing"):
        for _ in range(12):
            time.sleep(0.02)  # a tick that takes twice its period
            pacer.tick_done(True, stop)
    factor, fps = pacer.achieved()
    assert factor < 0.6 and 5 < fps < 60
    assert pacer.warned and len([r for r in caplog.records if "cannot keep up" in r.message]) == 1
