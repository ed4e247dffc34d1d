"""One rosbridge client's side of the server: its subscriptions, their outgoing queues and its status level.

Everything here runs on the server's event-loop thread (no locks). Each (client, topic) subscription
keeps a queue of encoded messages; a client's writer sends, among the queue heads whose throttle
interval has passed, the oldest message first, so messages published in one order reach the client
in that order (odometry, then the frame, then the clock). A queue holds at most ``queue_length``
messages and drops the oldest when a newer one arrives, so a client that reads slower than the twin
publishes gets the newest data, never an ever-growing backlog. ``queue_length`` 0 (the default, "no
queueing" in rosbridge) means: with a throttle, only the newest message waits for the interval's
end; without one, up to ``UNTHROTTLED_BUFFER`` messages wait for a slow client (a client that keeps
up gets every message, as from rosbridge).

rosbridge's own handler differs in one detail: with a throttle and no queue it drops messages
arriving inside the interval and sends the next one after it; here the newest of them is sent when
the interval ends (at most one message per ``throttle_rate`` either way).
"""

from __future__ import annotations

import asyncio
from collections import deque
from dataclasses import dataclass, field

STATUS_LEVELS = ("none", "error", "warning", "info")  # rosbridge's status levels, least verbose first
UNTHROTTLED_BUFFER = 8  # messages per topic waiting for a slow client with neither throttle nor queue_length
MAX_DIRECT_MESSAGES = 100  # status and service responses a client has not read yet (the oldest are dropped)


@dataclass(frozen=True)
class Outgoing:
    """One encoded message (UTF-8 JSON) and its place in the server's publication order."""

    seq: int
    payload: bytes


@dataclass(frozen=True)
class SubscriptionRequest:
    """What one ``subscribe`` asked for: ms between messages, messages to buffer (0: the newest only)."""

    throttle_ms: int = 0
    queue_length: int = 0


@dataclass
class Subscription:
    """One client's subscription to one topic, merged over the subscribe ids it sent (rosbridge's rule:
    the lowest throttle and the longest queue of them)."""

    requests: dict[str, SubscriptionRequest] = field(default_factory=dict)  # subscribe id -> request
    queue: deque[Outgoing] = field(default_factory=deque)
    next_send_s: float = 0.0  # loop time before which the throttle holds the next message back
    dropped: int = 0  # messages pushed out of the full queue by newer ones

    @property
    def throttle_s(self) -> float:
        return min((r.throttle_ms for r in self.requests.values()), default=0) / 1000.0

    @property
    def limit(self) -> int:
        """How many messages may wait (see the module docstring)."""
        queue_length = max((r.queue_length for r in self.requests.values()), default=0)
        if queue_length > 0:
            return queue_length
        return 1 if self.throttle_s > 0.0 else UNTHROTTLED_BUFFER

    def push(self, item: Outgoing) -> None:
        self.queue.append(item)
        while len(self.queue) > self.limit:
            self.queue.popleft()
            self.dropped += 1


class ClientSession:
    """A connected client: ``peer`` names it in logs; ``wake`` tells its writer that something is queued."""

    def __init__(self, client_id: int, peer: str) -> None:
        self.client_id = client_id
        self.peer = peer
        self.subscriptions: dict[str, Subscription] = {}
        self.advertised: dict[str, tuple[str, bool]] = {}  # topic -> (type, latch) this client publishes
        self.status_level = "none"  # roslibpy has no handler for status messages: none unless asked
        self.bad_messages = 0
        self.wake = asyncio.Event()
        self._direct: deque[Outgoing] = deque(maxlen=MAX_DIRECT_MESSAGES)  # replies, in no subscription

    def subscribe(self, topic: str, sub_id: str, request: SubscriptionRequest) -> bool:
        """Add (or replace) the subscription ``sub_id``; True when the client had no subscription to ``topic``."""
        new = topic not in self.subscriptions
        subscription = self.subscriptions.setdefault(topic, Subscription())
        subscription.requests[sub_id] = request
        while len(subscription.queue) > subscription.limit:
            subscription.queue.popleft()
        return new

    def is_subscribed(self, topic: str, sub_id: str | None = None) -> bool:
        subscription = self.subscriptions.get(topic)
        return subscription is not None and (sub_id is None or sub_id in subscription.requests)

    def unsubscribe(self, topic: str, sub_id: str | None) -> bool:
        """Drop the subscription ``sub_id`` (None: every one of ``topic``); True when none is left for the topic."""
        subscription = self.subscriptions.get(topic)
        if subscription is None:
            return False
        if sub_id is None:
            subscription.requests.clear()
        else:
            subscription.requests.pop(sub_id, None)
        if subscription.requests:
            return False
        del self.subscriptions[topic]
        return True

    def deliver(self, topic: str, item: Outgoing) -> None:
        subscription = self.subscriptions.get(topic)
        if subscription is not None:
            subscription.push(item)
            self.wake.set()

    def reply(self, item: Outgoing) -> None:
        """A message to this client alone (a service response, a status message)."""
        self._direct.append(item)
        self.wake.set()

    def wants_status(self, level: str) -> bool:
        return self.status_level != "none" and STATUS_LEVELS.index(level) <= STATUS_LEVELS.index(self.status_level)

    def next_due(self, now_s: float) -> tuple[Outgoing | None, float | None]:
        """The next message to send now (oldest first), or None and the seconds until a throttle releases one
        (None: nothing is queued)."""
        best: deque[Outgoing] | None = self._direct if self._direct else None
        best_subscription: Subscription | None = None
        wait_s: float | None = None
        for subscription in self.subscriptions.values():
            if not subscription.queue:
                continue
            if now_s < subscription.next_send_s:
                wait = subscription.next_send_s - now_s
                wait_s = wait if wait_s is None else min(wait_s, wait)
                continue
            if best is None or subscription.queue[0].seq < best[0].seq:
                best, best_subscription = subscription.queue, subscription
        if best is None:
            return None, wait_s
        if best_subscription is not None:
            best_subscription.next_send_s = now_s + best_subscription.throttle_s
        return best.popleft(), None
