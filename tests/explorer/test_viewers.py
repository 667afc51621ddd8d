"""The browser explorer and the Rerun recordings show the same thing: one palette, one robot, one
numbering; and switching episodes in the browser leaves only the chosen episode in its scene.

Runs on a dataset of three tasks with different bodies and keyframe counts (pick_and_lift,
stack_two_blocks, open_drawer), against a real viser server (no browser): the scene's node set is
read from the server's scene registry and from the message buffer a (re)connecting browser replays.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from explorer.ui.app import ExplorerContext, ServerTarget
from explorer.ui.scene import EPISODE_ROOT
from explorer.ui.session import ClientSession
from explorer.viewing import palette


@pytest.fixture
def session(multi_task_store, server) -> Iterator[ClientSession]:
    s = ClientSession(ExplorerContext(multi_task_store, user="t", robot_kind="collision"), ServerTarget(server))
    yield s
    s.close()


def registered_nodes(scene) -> set[str]:
    """Every node name of the server's scene registry (what the server will update or remove)."""
    return set(scene._handle_from_node_name)


def buffered_nodes(scene) -> set[str]:
    """The nodes a browser that connects now is sent: create messages in the buffer not removed after."""
    from viser._messages import RemoveSceneNodeMessage, _CreateSceneNodeMessage

    buffer = scene._websock_interface.get_message_buffer()
    with buffer.buffer_lock:
        messages = [buffer.message_from_id[i] for i in sorted(buffer.message_from_id)]
    names: set[str] = set()
    for m in messages:
        if isinstance(m, _CreateSceneNodeMessage):
            names.add(m.name)
        elif isinstance(m, RemoveSceneNodeMessage):
            names.discard(m.name)
    return names


def under_episode(names: set[str]) -> set[str]:
    return {n for n in names if n == EPISODE_ROOT or n.startswith(EPISODE_ROOT + "/")}


def one_pair_per_task(store) -> dict[str, dict]:
    """A failure pair of each task (its first sub-task), in task order."""
    rows = store.page(limit=500).rows
    out: dict[str, dict] = {}
    for r in sorted(rows, key=lambda r: (r["task"], r["failure_type"] == "none", r["subtask"])):
        out.setdefault(r["task"], r)
    assert len(out) == 3, f"expected three tasks, got {sorted(out)}"
    return out


def test_switching_episodes_leaves_only_the_chosen_episode(multi_task_store, session, server) -> None:
    pairs = one_pair_per_task(multi_task_store)
    scene = server.scene
    # what each episode draws on its own, in a fresh scene
    alone: dict[str, set[str]] = {}
    for task, row in pairs.items():
        import viser

        fresh_server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
        try:
            fresh = ClientSession(ExplorerContext(multi_task_store, user="t", robot_kind="collision"),
                                  ServerTarget(fresh_server))
            fresh.select(row["qa_id"])
            alone[task] = under_episode(registered_nodes(fresh_server.scene))
            fresh.close()
        finally:
            fresh_server.stop()
    assert alone["open_drawer"] != alone["stack_two_blocks"]  # the tasks draw different bodies
    bodies = {t: {n.split("/")[3] for n in names if n.startswith(f"{EPISODE_ROOT}/bodies/") and n.count("/") >= 3}
              for t, names in alone.items()}
    assert "drawer" in bodies["open_drawer"] and "drawer" not in bodies["stack_two_blocks"]
    order = ["open_drawer", "stack_two_blocks", "pick_and_lift", "stack_two_blocks", "open_drawer", "pick_and_lift"]
    for task in order:
        session.select(pairs[task]["qa_id"])
        assert session.scene.episode.task == task
        assert under_episode(registered_nodes(scene)) == alone[task], task
        assert under_episode(buffered_nodes(scene)) == alone[task], task
        assert session.scene.node_names() <= alone[task]
    # toggling to the nominal episode and back keeps one episode too
    session.toggle_nominal()
    session.toggle_nominal()
    assert under_episode(buffered_nodes(scene)) == alone[order[-1]]


def _rrd_rows(path: Path) -> dict[str, list[dict]]:
    from rerun.chunk import RrdReader

    reader = RrdReader(path)
    assert reader.recordings()
    rows: dict[str, list[dict]] = defaultdict(list)
    for chunk in reader.stream().to_chunks():
        rows[chunk.entity_path] += chunk.to_record_batch().to_pylist()
    return rows


def _rgb(packed: int) -> tuple[int, int, int]:
    """An RGB triple of Rerun's packed 0xRRGGBBAA colour."""
    return (packed >> 24) & 255, (packed >> 16) & 255, (packed >> 8) & 255


def test_subtask_colours_are_the_same_in_rerun_and_in_the_browser(multi_task_store, multi_task_root, session,
                                                                  server, tmp_path: Path) -> None:
    pytest.importorskip("rerun")
    from explorer.rerun import save_episode
    from explorer.viewing import read_with_nominal

    row = one_pair_per_task(multi_task_store)["stack_two_blocks"]  # six sub-tasks: more colours than two
    session.select(row["qa_id"])
    ep = session.scene.episode
    handles = server.scene._handle_from_node_name
    # browser: the path's segment colours by sub-task, and each keyframe marker's colour
    path = handles[f"{EPISODE_ROOT}/ee_path"]
    colors = np.asarray(path.colors).reshape(-1, 2, 3)[:, 0]
    sub = np.array([ep.subtask_of_row(i) for i in range(ep.num_steps - 1)])
    browser_path = {int(k): tuple(int(c) for c in colors[sub == k][0]) for k in np.unique(sub)}
    browser_marker = {kf.k: tuple(int(c) for c in handles[f"{EPISODE_ROOT}/keyframes/k{kf.k}/target"].color)
                      for kf in ep.keyframes}
    # Rerun: the same episode written to a recording and read back
    episode, nominal = read_with_nominal(multi_task_root, ep.episode_id)
    rows = _rrd_rows(save_episode(tmp_path / "ep.rrd", episode, nominal=nominal))
    strip = next(r for r in rows["/world/ee_path"] if r.get("LineStrips3D:colors"))
    rerun_path = {}
    for label, packed in zip(strip["LineStrips3D:labels"], strip["LineStrips3D:colors"], strict=True):
        k = int(label.removeprefix("sub-task ")) - 1  # labels are numbered from 1
        rerun_path.setdefault(k, _rgb(packed))
    rerun_marker = {kf.k: _rgb(rows[f"/world/keyframes/k{kf.k}"][0]["Points3D:colors"][0]) for kf in ep.keyframes}
    assert len(browser_path) >= 4
    assert browser_path == rerun_path
    assert browser_marker == rerun_marker
    for kf in ep.keyframes:
        assert browser_marker[kf.k] == (palette.PERTURBED_RGB if kf.perturbed else palette.subtask_rgb(kf.k))
    assert browser_path[1] == palette.subtask_rgb(1)  # sub-task 2 (stored k=1): one colour in both


def test_robot_links_are_posed_by_the_replay_model(multi_task_store, session, server) -> None:
    row = one_pair_per_task(multi_task_store)["pick_and_lift"]
    session.select(row["qa_id"])
    ep = session.scene.episode
    session.timeline.seek(ep.num_steps // 2)
    poses = ep.robot.link_poses(ep.q[session.scene.row])  # what the Rerun recording logs at that step
    handles = server.scene._handle_from_node_name
    assert set(session.scene.robot.frames) == set(ep.robot.link_names)
    for link, pose in poses.items():
        assert np.allclose(handles[f"/robot/{link}"].position, pose[:3, 3], atol=1e-6), link
    hand = next(n for n in handles if n.startswith("/robot/panda_hand/mesh"))
    assert tuple(int(c) for c in handles[hand].color) == palette.robot_link_rgb("panda_hand")


def test_one_numbering_in_title_readout_and_step_box(multi_task_store, session) -> None:
    row = next(r for r in multi_task_store.page(limit=500).rows if r["task"] == "stack_two_blocks" and r["subtask"] == 3)
    session.select(row["qa_id"])
    ep = session.scene.episode
    n = len(ep.keyframes)
    assert f"sub-task 4 of {n}" in row["question"] or "sub-task" not in row["question"]
    assert f"sub-task 4 of {n}" in session.pair.title.content  # the stored subtask is 3
    assert f"sub-task 4 of {n}" in session.timeline.step_md.content
    assert session.timeline.subtask.value.startswith("sub-task 4: ")
    session.timeline.slider.value = int(ep.steps[len(ep.steps) // 3])  # as the browser sets it
    assert f"step {session.timeline.slider.value} " in session.timeline.step_md.content
    label = session.browse.results.value
    assert " sub-task 4 " in label


def _option_counts(dropdown) -> dict[str, int]:
    """value -> the count its label shows (``"all"`` for the first option)."""
    out = {}
    for label in dropdown.handle.options:
        value = dropdown._values[label]
        out[value] = int(label.rsplit("(", 1)[1].rstrip(")"))
    return out


def test_facet_options_say_what_choosing_them_gives(multi_task_store, session) -> None:
    from store.queries import QAFilter

    browse = session.browse
    for choice in ({"task": "stack_two_blocks"}, {"failure_type": "translation_x"},
                   {"task": "stack_two_blocks", "failure_type": "none"}, {"review_status": "unreviewed"}):
        browse.set_filter(**{"task": "all", "failure_type": "all", "review_status": "all", **choice})
        flt = session.state.qa_filter()
        for dim, dropdown in (("task", browse.task), ("failure_type", browse.failure_type),
                              ("review_status", browse.review)):
            for value, shown in _option_counts(dropdown).items():
                target = flt.replace(**{dim: None if value == "all" else value})
                assert shown == multi_task_store.facets(target)["total"], (choice, dim, value)
        # choosing an option gives as many pairs as it said
        some = next(v for v, n in _option_counts(browse.failure_type).items() if v != "all" and n > 0)
        said = _option_counts(browse.failure_type)[some]
        browse.failure_type.handle.value = browse.failure_type._labels[some]  # as the browser sets it
        assert session.state.total == said
    browse.set_filter(task="stack_two_blocks", failure_type="all", review_status="all")
    other = _option_counts(browse.task)["pick_and_lift"]
    assert other == multi_task_store.facets(QAFilter(task="pick_and_lift"))["total"] > 0  # not "(0)"
