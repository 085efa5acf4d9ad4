"""The report's figures and HTML (leaderboards/report.py), from a real tiny sweep on the batch
reactor: the certified optimum, NMPC, a floor, the random policy and two learned entries (PPO
and TD3, three training seeds each, trained for a few hundred env steps)."""

from __future__ import annotations

import dataclasses
import json
import math
import re
from collections import defaultdict

import gymnasium as gym
import numpy as np
import pytest

from leaderboards.metrics import scores
from leaderboards.report import (
    MAX_STATE_PANELS,
    _state_subset,
    learning_figure,
    markdown_html,
    markdown_inline_html,
    render,
    score_compute_figure,
    trajectory_figure,
)
from leaderboards.store import ResultsStore
from leaderboards.sweep import run_sweep

ID = "ocp_envs/BatchReactor-v0"
ENTRIES = ["certified-optimum", "nmpc", "constant", "random", "ppo", "td3"]
TRAIN_STEPS = {"ppo": 1024, "td3": 300}


@pytest.fixture(scope="module")
def store(tmp_path_factory) -> ResultsStore:
    import baselines.rl

    tmp = tmp_path_factory.mktemp("figures")
    train = baselines.rl.train

    def tiny(env_id, algo, seed, **kw):
        return train(
            env_id, algo, seed, **{**kw, "timesteps": TRAIN_STEPS[algo]}, tensorboard=False
        )

    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("OCP_ENVS_CACHE", str(tmp / "cache"))
        mp.setattr(baselines.rl, "train", tiny)  # the learned entries import it when they run
        return run_sweep(
            [ID],
            ENTRIES,
            db=tmp / "r.sqlite",
            workers=1,
            seeds=(1000, 1001),
            work_dir=tmp / "runs",
            log=lambda s: None,
        )


def _nominal_rows(store: ResultsStore) -> list[dict]:
    return [e for e in store.episodes() if e["env_id"] == ID and e["split"] == "nominal"]


def test_trajectory_figure_draws_the_best_learned_entry_and_the_optimum_per_state_and_control(
    store,
):
    all_scores = scores(store.episodes(), store.jobs())
    nominal = [s for s in all_scores if s.env_id == ID and s.split == "nominal"]
    learned = [s for s in nominal if s.kind == "learned"]
    assert {s.entry for s in learned} == {"ppo", "td3"} and all(s.feasible for s in learned)
    best = max(learned, key=lambda s: s.score)
    other = next(s.entry for s in learned if s is not best)

    fig = trajectory_figure(store, all_scores, ID).figure
    model = gym.make(ID).unwrapped.problem.model
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert len(axes) == len(model.states) + len(model.controls)
    for ax, v in zip(axes, (*model.states, *model.controls), strict=True):
        label = ax.get_ylabel()
        assert label.startswith(v.name + " [") and label.endswith("]")
        assert v.unit in label or (v.unit == "1" and label.endswith("[-]"))
    assert all(ax.get_xlabel().startswith("t [") for ax in axes[-len(model.controls) :])

    # every state panel shows the optimum and the best learned entry, not the other learned one
    drawn = [{a.get_gid() for a in ax.get_children() if a.get_gid()} for ax in axes]
    for i, gids in enumerate(drawn):
        kind = "x" if i < len(model.states) else "u"
        assert {f"{kind}-certified-optimum", f"{kind}-{best.entry}", f"{kind}-nmpc"} <= gids
        assert f"{kind}-{other}" not in gids and f"{kind}-random" not in gids

    # ... with the recorded trajectory of its median training seed (by mean nominal J)
    per_job = defaultdict(list)
    for e in _nominal_rows(store):
        if e["entry"] == best.entry:
            per_job[e["job_key"]].append(e["objective"])
    keys = sorted(per_job, key=lambda k: np.mean(per_job[k]))
    assert len(keys) == 3
    want = np.array(store.trajectories()[keys[1]]["x"])
    for i, ax in enumerate(axes[: len(model.states)]):
        line = next(ln for ln in ax.lines if ln.get_gid() == f"x-{best.entry}")
        np.testing.assert_array_equal(line.get_ydata(), want[:, i])
    opt_key = next(j["job_key"] for j in store.jobs() if j["entry"] == "certified-optimum")
    opt = next(ln for ln in axes[0].lines if ln.get_gid() == "x-certified-optimum")
    np.testing.assert_array_equal(
        opt.get_ydata(), np.array(store.trajectories()[opt_key]["x"])[:, 0]
    )

    # one legend for the figure, none inside the panels
    assert len(fig.legends) == 1 and all(ax.get_legend() is None for ax in axes)
    texts = [t.get_text() for t in fig.legends[0].get_texts()]
    assert any(t.startswith(f"{best.entry} (best learned") for t in texts)


def test_the_caption_names_the_grey_optimum_only_where_its_trajectory_is_drawn(store):
    from leaderboards.report import _Rows

    all_scores = scores(store.episodes(), store.jobs())
    drawn = trajectory_figure(store, all_scores, ID)
    assert "The certified optimum is the thick grey line" in drawn.caption
    rows = _Rows.load(store)
    opt_keys = {k for k, j in rows.jobs.items() if j["entry"] == "certified-optimum"}
    assert opt_keys and opt_keys <= set(rows.trajectories)
    without = dataclasses.replace(
        rows, trajectories={k: v for k, v in rows.trajectories.items() if k not in opt_keys}
    )
    fig = trajectory_figure(store, all_scores, ID, without)
    assert "grey" not in fig.caption and "No trajectory of the certified optimum" in fig.caption
    gids = {a.get_gid() for ax in fig.figure.axes for a in ax.get_children() if a.get_gid()}
    learned = [s for s in all_scores if s.kind == "learned" and s.split == "nominal"]
    best = max(learned, key=lambda s: s.score)
    assert "x-certified-optimum" not in gids and {"x-nmpc", f"x-{best.entry}"} <= gids


def test_many_states_are_cut_to_those_that_differ_most_from_the_optimum():
    rng = np.random.default_rng(0)
    t = np.linspace(0.0, 1.0, 50)[:, None]
    optimum = np.sin(3 * t + np.arange(28)) + 0.01 * rng.standard_normal((50, 28))
    entry = optimum.copy()
    far = [4, 11, 17, 20, 21, 25, 26, 27, 2]  # nine states, each off by a different amount
    for rank, i in enumerate(far):
        entry[:, i] += 0.5 - 0.05 * rank
    chosen = _state_subset([optimum, entry], optimum, MAX_STATE_PANELS)
    assert chosen == sorted(far[:MAX_STATE_PANELS])  # the last (the least off) is left out
    assert _state_subset([optimum], optimum, 30) == list(range(28))


def test_learning_curves_show_seed_means_and_lines_at_j_star_and_the_best_controller(store):
    all_scores = scores(store.episodes(), store.jobs())
    ax = learning_figure(store, all_scores, ID).figure.axes[0]
    rows = _nominal_rows(store)
    j_star = np.mean([e["reference"] for e in rows])
    nominal = {s.entry: s for s in all_scores if s.env_id == ID and s.split == "nominal"}
    controllers = [s for s in nominal.values() if s.kind == "controller"]
    best = max(controllers, key=lambda s: s.score)
    best_j = np.mean([e["objective"] for e in rows if e["entry"] == best.entry])
    lines = {ln.get_gid(): ln for ln in ax.lines if ln.get_gid()}
    np.testing.assert_allclose(lines["j-star"].get_ydata(), [j_star, j_star], rtol=1e-12)
    np.testing.assert_allclose(lines["best-controller"].get_ydata(), [best_j] * 2, rtol=1e-12)
    assert lines["j-star"].get_label().startswith("J* = ")
    assert best.entry in lines["best-controller"].get_label()

    # each learned entry: the mean of its three seeds' stored curves, where they all have a point
    jobs = {j["job_key"]: j for j in store.jobs()}
    for entry in ("ppo", "td3"):
        curves = defaultdict(dict)
        for c in store.curves():
            if jobs[c["job_key"]]["entry"] == entry:
                curves[c["job_key"]][c["env_steps"]] = c["objective"]
        assert len(curves) == 3
        common = sorted(set.intersection(*(set(c) for c in curves.values())))
        assert len(common) >= 5  # runs stopped at their plateau share the early marks only
        line = next(ln for ln in ax.lines if ln.get_label() == f"{entry}: mean of 3 seeds")
        x, y = np.asarray(line.get_xdata()), np.asarray(line.get_ydata())
        for step in common:
            want = np.mean([c[step] for c in curves.values()])
            assert y[np.flatnonzero(x == step)[0]] == pytest.approx(want, rel=1e-12)
    assert ax.get_xlabel() == "env steps of training"


def test_score_compute_figure_draws_finite_scores_and_is_left_out_without_any(store):
    """A store without the random policy's rows yet (a long sweep rendered halfway) has no
    defined score: the figure is left out instead of failing on an empty log axis."""
    all_scores = scores(store.episodes(), store.jobs())
    nominal = [s for s in all_scores if s.env_id == ID and s.split == "nominal"]
    fig = score_compute_figure(all_scores, ID)
    assert fig is not None
    drawn = sum(len(c.get_offsets()) for c in fig.figure.axes[0].collections)
    assert drawn == len(nominal) == len(ENTRIES)

    undefined = [dataclasses.replace(s, score=math.nan) for s in all_scores]
    assert score_compute_figure(undefined, ID) is None
    one = [dataclasses.replace(s, score=math.nan) if s.entry != "nmpc" else s for s in all_scores]
    only = score_compute_figure(one, ID).figure.axes[0]
    assert [t.get_text() for t in only.texts] == ["nmpc"]


def test_index_html_renders_the_markdown(store, tmp_path):
    readme, index, _ = render(store, tmp_path / "rep", "ocp-envs report --db r.sqlite", "quick")
    page, md = index.read_text(), readme.read_text()
    assert "`leaderboards/metrics.py`" in md  # the README keeps its markdown
    assert "<code>leaderboards/metrics.py</code>" in page
    assert "<code>ocp-envs report --db r.sqlite</code>" in page
    assert "`" not in page  # no code span left as literal backticks
    assert "<li>budget: quick</li>" in page and "<ul>" in page
    assert page.count("<figcaption>") == 3
    for src in re.findall(r'<img src="([^"]+)"', page):
        assert (index.parent / src).is_file(), src
    assert "<script" not in page


def test_markdown_becomes_plain_html_and_raw_html_is_escaped():
    out = markdown_html("## Head\n\n**bold** [link](https://example.org) `x_1`\n\n- item\n")
    assert "<h2>Head</h2>" in out and "<strong>bold</strong>" in out
    assert '<a href="https://example.org">link</a>' in out and "<code>x_1</code>" in out
    assert "<li>item</li>" in out
    assert markdown_inline_html("J* = 1 and `<b>`, <script>x</script>") == (
        "J* = 1 and <code>&lt;b&gt;</code>, &lt;script&gt;x&lt;/script&gt;"
    )
    assert "<a" not in markdown_html("[x](javascript:alert(1))")


def test_each_seeds_score_averages_to_the_entrys_score_and_the_report_aggregates_them(
    store, tmp_path
):
    """The per-seed scores (the runs of the IQM) average to the table's score; the README's
    cross-env table shows their IQM and mean; every learned run has its plateau verdict."""
    from leaderboards.aggregate import aggregates, seed_scores

    episodes, jobs = store.episodes(), store.jobs()
    per_seed = seed_scores(episodes, jobs)
    table = {s.entry: s for s in scores(episodes, jobs) if s.split == "nominal"}
    for (env, entry), seeds in per_seed.items():
        assert env == ID and table[entry].kind == "learned" and len(seeds) == 3
        assert np.mean(list(seeds.values())) == pytest.approx(table[entry].score, rel=1e-12)
    readme, _, _ = render(store, tmp_path, "test", "tiny", figures=True)
    text = readme.read_text()
    for a in aggregates(per_seed):
        assert f"| `{a.entry}` | 1 | 3 | {a.iqm:.2f} [" in text
    assert (tmp_path / "figures" / "performance-profiles.svg").is_file()
    section = text.split("## Training to the plateau", 1)[1]
    learned_jobs = [j for j in jobs if j["kind"] == "learned"]
    assert len(learned_jobs) == 6
    for j in learned_jobs:
        verdict = json.loads(j["config"])["plateau"]["verdict"]
        row = f"| `{ID}` | `{j['entry']}` | {j['train_seed']} | {j['train_env_steps']:,} |"
        assert row in section and verdict in section.split(row, 1)[1].splitlines()[0]
    assert "## Best learned entry per env" in text


def test_a_run_flat_because_every_last_quarter_episode_violates_is_a_plateau_at_the_floor():
    """The plateau table tells a run that is flat at 0 points because all its evaluation
    episodes of the last quarter violate a constraint from a feasible plateau, with the share
    of violating episodes computed from the stored curve."""
    from leaderboards.sections import last_quarter_violating, plateau_section

    # 3 episodes per evaluation; last quarter of the first run: steps >= 0.75 * 40 = 30
    infeasible = [[10, -50.0, 9.0, 3], [20, -1.0, 5.0, 2], [30, 0.0, 4.0, 3], [40, 0.0, 4.0, 3]]
    feasible = [[10, 20.0, 9.0, 3], [20, 80.0, 5.0, 1], [30, 90.0, 4.0, 1], [40, 90.0, 4.0, 0]]
    assert last_quarter_violating(infeasible, 3) == 1.0
    assert last_quarter_violating(feasible, 3) == pytest.approx(1 / 6)
    assert math.isnan(last_quarter_violating([], 3))

    def job(entry, curve):
        plateau = {
            "verdict": "plateau",
            "curve": curve,
            "episodes": 3,
            "cap": 160,
            "movement_points": 0.0,
            "criterion": "flat",
        }
        return {
            "kind": "learned",
            "env_id": "e-v0",
            "entry": entry,
            "train_seed": 0,
            "train_env_steps": 40,
            "config": json.dumps({"plateau": plateau}),
        }

    text = "\n".join(plateau_section([job("a", infeasible), job("b", feasible)]))
    row_a = next(r for r in text.splitlines() if r.startswith("| `e-v0` | `a` |"))
    row_b = next(r for r in text.splitlines() if r.startswith("| `e-v0` | `b` |"))
    assert "| 100% | plateau at the floor |" in row_a
    assert "| 17% | plateau |" in row_b
    assert "2 of 2 runs reached the plateau. 1 of them *plateau at the floor*" in text


def test_a_figure_saved_twice_is_the_same_file(tmp_path):
    """No date and no random element ids in the SVG: a re-render of the same store changes no
    figure byte (the committed report's figures change only with their content)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from leaderboards.report import save_svg

    paths = []
    for k in range(2):
        fig, ax = plt.subplots()
        ax.fill_between([0, 1, 2], [0, 1, 0], [1, 2, 1])  # clip paths and markers get ids
        ax.plot([0, 1, 2], [1, 0, 1], marker="o")
        paths.append(tmp_path / f"f{k}.svg")
        save_svg(fig, paths[-1])
        plt.close(fig)
    a, b = (p.read_bytes() for p in paths)
    assert a == b and b"<dc:date>" not in a
