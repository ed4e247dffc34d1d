"""Sequential search (CoW, VLFM, L3MVN adapted to MOS) and VLFM's StO reset on a target switch."""

from __future__ import annotations

from finder.agent.search import FinderAgent
from finder.baselines.scorers import SceneMapReset
from tests.finder.baselines.helpers import RecordingScorer, make


def _both_seen_first(i: int) -> tuple[str, ...]:
    return ("tv", "sofa") if i < 2 else ()


def test_sequential_tracks_only_the_current_target_and_advances_on_find() -> None:
    agent, _, _ = make("cow", _both_seen_first, targets=("tv", "sofa"))
    assert isinstance(agent, FinderAgent)
    agent.step()
    agent.step()
    assert agent.tracker.tracks("sofa") == [] and len(agent.tracker.tracks("tv", confirmed_only=True)) == 1
    assert agent.maps.targets == ("tv",) and agent.active_targets == ["tv"]
    for _ in range(40):
        status = agent.step()
        if status.found_now:
            break
    assert status.found_now == ("tv",) and status.remaining == ("sofa",)
    assert agent.maps.targets == ("sofa",) and agent.active_targets == ["sofa"]


def test_all_at_once_tracks_every_target() -> None:
    agent, _, _ = make("finder", _both_seen_first, targets=("tv", "sofa"))
    assert isinstance(agent, FinderAgent)
    agent.step()
    agent.step()
    assert agent.tracker.tracks("sofa") and agent.tracker.tracks("tv")
    assert agent.maps.targets == ("tv", "sofa")


def test_vlfm_scores_one_prompt_and_resets_sto_on_switch() -> None:
    scorer = RecordingScorer(0.8)
    agent, _, _ = make("vlfm", lambda i: ("tv",) if i < 2 else (), targets=("tv", "sofa"), scorer=scorer)
    assert isinstance(agent, FinderAgent)
    scene_before = agent.maps.scene
    status = agent.step()
    while not status.found_now:
        assert agent.maps.scene.confidence.max() > 0.0 and agent.maps.scene.values.max() > 0.0
        status = agent.step()
        assert status.decision_index < 40
    assert status.found_now == ("tv",)
    assert agent.maps.scene is scene_before and agent.maps.scene.targets == ("sofa",)
    assert not agent.maps.scene.confidence.any() and not agent.maps.scene.values.any()
    agent.step()
    assert agent.maps.scene.values.max() > 0.0  # the new prompt's map fills again
    assert set(scorer.calls) == {("tv",), ("sofa",)}
    assert scorer.calls.index(("sofa",)) == status.decision_index + 1
    assert isinstance(agent.on_target_switch, SceneMapReset) and agent.on_target_switch.resets == 1
