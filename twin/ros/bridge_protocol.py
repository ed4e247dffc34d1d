"""The rosbridge v2 operations on the server's side, with no I/O: what each client message does.

:class:`BridgeProtocol` keeps the topics (type, publishers, latched message), the connected
clients (:class:`twin.ros.client_session.ClientSession`) and the server's callbacks, and turns each
incoming JSON text into deliveries to client queues and callback calls. It runs on the server's
event-loop thread only, except ``add_callback`` and the counts, which any thread may use. The
WebSocket side is :mod:`twin.ros.rosbridge_server`; the semantics are listed in its docstring.
"""

from __future__ import annotations

import itertools
import json
import logging
import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from twin.ros.client_session import STATUS_LEVELS, ClientSession, Outgoing, SubscriptionRequest

LOG = logging.getLogger("twin.ros.rosbridge_server")
MessageCallback = Callable[[dict[str, Any]], None]
SERVER_PUBLISHER = 0  # the id of the server's own publisher; clients are numbered from 1
LOUD_COMPLAINTS = 10  # bad messages of one client logged as warnings; later ones at debug level
UNSUPPORTED_OPS = ("advertise_service", "unadvertise_service", "service_response", "advertise_action",
                   "unadvertise_action", "send_action_goal", "cancel_action_goal", "action_feedback",
                   "action_result", "fragment", "png", "auth")
SERVICE_REFUSAL = "the twin's rosbridge server serves topics only: no services (use the topics a TurtleBot2 publishes)"


def resolve_topic(name: str) -> str:
    """The global name of a topic: rosbridge's node lives in the root namespace."""
    return name if name.startswith("/") else "/" + name


def encode_publish(topic: str, msg: dict[str, Any]) -> bytes:
    """The ``publish`` operation carrying ``msg`` on ``topic``, as UTF-8 JSON."""
    return json.dumps({"op": "publish", "topic": topic, "msg": msg}, separators=(",", ":")).encode()


class BadRequestError(Exception):
    """A client message the server cannot act on (its text says why)."""


@dataclass
class TopicState:
    """What the server knows of a topic: its type, who publishes it and its latched message."""

    type: str | None = None
    publishers: set[int] = field(default_factory=set)  # client ids; SERVER_PUBLISHER for the server's topics
    latched: Outgoing | None = None
    latched_by: int | None = None


class BridgeProtocol:
    """The server's state and the client operations (see the module docstring)."""

    def __init__(self) -> None:
        self.sessions: dict[int, ClientSession] = {}
        self.topics: dict[str, TopicState] = {}
        self.subscribers: dict[str, int] = {}  # topic -> clients subscribed (read by any thread)
        self._callbacks: dict[str, tuple[MessageCallback, ...]] = {}
        self._callbacks_lock = threading.Lock()
        self._client_ids = itertools.count(1)
        self._seq = itertools.count()

    # -- the server's side --------------------------------------------------------------------------
    def add_callback(self, topic: str, callback: MessageCallback) -> None:
        with self._callbacks_lock:
            self._callbacks[topic] = (*self._callbacks.get(topic, ()), callback)

    def register_server_topic(self, topic: str, type_name: str) -> None:
        state = self.topics.setdefault(topic, TopicState())
        if state.type not in (None, type_name):
            LOG.warning("topic %s: the twin publishes %s, a client advertised %s", topic, type_name, state.type)
        state.type = type_name
        state.publishers.add(SERVER_PUBLISHER)

    def fan_out(self, topic: str, payload: bytes, latched_by: int | None) -> None:
        """Queue ``payload`` for every subscriber of ``topic``; keep it as the latched message if latched."""
        item = Outgoing(next(self._seq), payload)
        if latched_by is not None:
            state = self.topics.setdefault(topic, TopicState())
            state.latched, state.latched_by = item, latched_by
        for session in self.sessions.values():
            session.deliver(topic, item)

    # -- connections --------------------------------------------------------------------------------
    def connect(self, peer: str) -> ClientSession:
        session = ClientSession(next(self._client_ids), peer)
        self.sessions[session.client_id] = session
        return session

    def disconnect(self, session: ClientSession) -> None:
        """Forget a client: what it advertised (and latched) and what it subscribed to."""
        self.sessions.pop(session.client_id, None)
        for topic in list(session.advertised):
            self._release(session, topic)
        for topic in list(session.subscriptions):
            self.subscribers[topic] = max(0, self.subscribers.get(topic, 0) - 1)
        session.subscriptions.clear()

    def receive(self, session: ClientSession, raw: str | bytes) -> None:
        """One incoming message: acted on, or logged and dropped (never raised)."""
        if isinstance(raw, bytes):
            self.complain(session, "error", "binary (CBOR / BSON) messages are not supported: send JSON text")
            return
        try:
            message = json.loads(raw)
        except (ValueError, RecursionError) as error:
            self.complain(session, "error", f"not JSON ({str(error)[:100]}): {raw[:80]!r}")
            return
        if not isinstance(message, dict) or not isinstance(message.get("op"), str):
            self.complain(session, "error", f"not a rosbridge message (an object with a string op): {raw[:80]!r}")
            return
        op = message["op"]
        handler = self._handlers().get(op)
        try:
            if handler is not None:
                handler(session, message)
            elif op in UNSUPPORTED_OPS:
                raise BadRequestError(f"op {op!r} is not supported by the twin's rosbridge server (topics only)")
            else:
                raise BadRequestError(f"unknown op {op!r}")
        except BadRequestError as error:
            self.complain(session, "error", str(error), message.get("id"))
        except Exception:  # a bug here must not take the server down with it
            LOG.exception("rosbridge server: internal error on op %r from %s", op, session.peer)

    def complain(self, session: ClientSession, level: str, text: str, op_id: object = None) -> None:
        """Log a problem with a client's message, and tell the client if it asked for status at ``level``."""
        session.bad_messages += 1
        log_level = logging.WARNING if session.bad_messages <= LOUD_COMPLAINTS else logging.DEBUG
        LOG.log(log_level, "rosbridge client %s: %s", session.peer, text)
        if session.wants_status(level):
            status: dict[str, Any] = {"op": "status", "level": level, "msg": text}
            if op_id is not None:
                status["id"] = op_id
            self._reply(session, status)

    # -- operations -----------------------------------------------------------------------------------
    def _handlers(self) -> dict[str, Callable[[ClientSession, dict[str, Any]], None]]:
        return {"advertise": self._advertise, "unadvertise": self._unadvertise, "publish": self._publish,
                "subscribe": self._subscribe, "unsubscribe": self._unsubscribe,
                "call_service": self._call_service, "set_level": self._set_level}

    def _advertise(self, session: ClientSession, message: dict[str, Any]) -> None:
        topic, type_name = _topic(message), _text(message, "type")
        known = self._known_type(topic)
        if known is not None and known != type_name:
            raise BadRequestError(f"advertise {topic} as {type_name}: the topic exists with type {known}")
        session.advertised[topic] = (type_name, message.get("latch") is True)
        state = self.topics.setdefault(topic, TopicState())
        state.type = type_name
        state.publishers.add(session.client_id)

    def _unadvertise(self, session: ClientSession, message: dict[str, Any]) -> None:
        topic = _topic(message)
        if topic not in session.advertised:
            self.complain(session, "warning", f"unadvertise {topic}: this client does not advertise it")
            return
        self._release(session, topic)

    def _publish(self, session: ClientSession, message: dict[str, Any]) -> None:
        """Deliver to subscribers (the sender too, if subscribed) and to the server's callbacks. A topic the
        client did not advertise is accepted (as rosbridge does when it knows the topic)."""
        topic, msg = _topic(message), message.get("msg")
        if not isinstance(msg, dict):
            raise BadRequestError(f"publish on {topic}: 'msg' must be a JSON object, got {type(msg).__name__}")
        advertised_latch = session.advertised.get(topic, ("", False))[1]
        latch = advertised_latch or message.get("latch") is True
        if latch or self.subscribers.get(topic, 0):
            self.fan_out(topic, encode_publish(topic, msg), session.client_id if latch else None)
        for callback in self._callbacks.get(topic, ()):
            try:
                callback(msg)
            except Exception:
                LOG.exception("rosbridge server: the callback of %s failed on a message from %s", topic, session.peer)

    def _subscribe(self, session: ClientSession, message: dict[str, Any]) -> None:
        topic = _topic(message)
        type_name, known = message.get("type"), self._known_type(topic)
        if isinstance(type_name, str) and type_name and known is not None and known != type_name:
            raise BadRequestError(f"subscribe {topic} as {type_name}: the topic has type {known}")
        compression = message.get("compression")
        if compression not in (None, "", "none"):
            raise BadRequestError(f"subscribe {topic}: compression {compression!r} is not supported (only 'none')")
        request = SubscriptionRequest(_count(message, "throttle_rate"), _count(message, "queue_length"))
        if session.subscribe(topic, _id(message) or "", request):
            self.subscribers[topic] = self.subscribers.get(topic, 0) + 1
            state = self.topics.get(topic)
            if state is not None and state.latched is not None:
                session.deliver(topic, state.latched)

    def _unsubscribe(self, session: ClientSession, message: dict[str, Any]) -> None:
        topic, sub_id = _topic(message), _id(message)
        if not session.is_subscribed(topic, sub_id):
            self.complain(session, "warning", f"unsubscribe {topic} (id {sub_id}): no such subscription")
            return
        if session.unsubscribe(topic, sub_id):
            self.subscribers[topic] = max(0, self.subscribers.get(topic, 0) - 1)

    def _call_service(self, session: ClientSession, message: dict[str, Any]) -> None:
        service = _text(message, "service")
        LOG.info("rosbridge client %s called service %s: refused (topics only)", session.peer, service)
        reply: dict[str, Any] = {"op": "service_response", "service": service, "values": SERVICE_REFUSAL,
                                 "result": False}
        if "id" in message:
            reply["id"] = message["id"]
        self._reply(session, reply)

    def _set_level(self, session: ClientSession, message: dict[str, Any]) -> None:
        level = message.get("level")
        if level not in STATUS_LEVELS:
            LOG.warning("rosbridge client %s: set_level %r is not one of %s (dropped)", session.peer, level,
                        ", ".join(STATUS_LEVELS))
            return
        session.status_level = str(level)

    # -- internals ------------------------------------------------------------------------------------
    def _reply(self, session: ClientSession, message: dict[str, Any]) -> None:
        session.reply(Outgoing(next(self._seq), json.dumps(message).encode()))

    def _known_type(self, topic: str) -> str | None:
        state = self.topics.get(topic)
        return None if state is None else state.type

    def _release(self, session: ClientSession, topic: str) -> None:
        """``session`` no longer publishes ``topic``: its latched message goes, and the topic's type once
        nobody publishes it."""
        session.advertised.pop(topic, None)
        state = self.topics.get(topic)
        if state is None:
            return
        state.publishers.discard(session.client_id)
        if state.latched_by == session.client_id:
            state.latched, state.latched_by = None, None
        if not state.publishers:
            del self.topics[topic]


def _text(message: dict[str, Any], key: str) -> str:
    value = message.get(key)
    if not isinstance(value, str) or not value:
        raise BadRequestError(f"{message['op']}: field {key!r} must be a non-empty string, got {value!r:.80}")
    return value


def _topic(message: dict[str, Any]) -> str:
    return resolve_topic(_text(message, "topic"))


def _id(message: dict[str, Any]) -> str | None:
    value = message.get("id")
    return None if value is None else str(value)


def _count(message: dict[str, Any], key: str) -> int:
    """A non-negative integer field (0 when absent)."""
    value = message.get(key, 0)
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise BadRequestError(f"{message['op']}: field {key!r} must be a non-negative integer, got {value!r:.80}")
    return value
