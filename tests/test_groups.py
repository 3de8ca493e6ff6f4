"""python -m eval.groups: per-group tables from episodes.csv files, against answers by hand."""

import csv

import pytest

from eval.groups import main

COLUMNS = ["policy", "scenario_seed", "material", "mass_kg", "disturbance", "dropped", "crushed", "lost", "mean_grip_force_n", "safety_margin"]


def write(path, rows):
    with open(path, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(COLUMNS)
        writer.writerows(rows)
    return path


def test_groups_by_cup_class_counts_and_medians_by_hand(tmp_path, capsys):
    # train's paper cups weigh 0.08-0.32 kg: 0.36 kg is heavy, 0.06 kg light.
    a = write(tmp_path / "a.csv", [
        ["p", 1, "paper", 0.36, "impulse", "False", "True", "True", 2.0, 1.5],
        ["p", 2, "paper", 0.38, "pour", "False", "False", "False", 4.0, 2.5],
        ["p", 3, "paper", 0.37, "pour", "False", "False", "False", 3.0, 3.5],
        ["p", 4, "paper", 0.06, "pour", "True", "False", "True", 1.0, 4.0],
        ["rule-based", 1, "paper", 0.36, "impulse", "False", "False", "False", 5.0, 6.0],
    ])  # fmt: skip
    # The controller again, on the same scenario, beside another run: it counts once.
    b = write(tmp_path / "b.csv", [["rule-based", 1, "paper", 0.36, "impulse", "False", "False", "False", 5.0, 6.0]])
    out = tmp_path / "groups.csv"
    assert main([str(a), str(b), "--out", str(out)]) == 0
    rows = {(r["policy"], r["group"]): r for r in csv.DictReader(open(out))}
    heavy = rows[("p", "paper heavy")]
    assert (heavy["episodes"], heavy["lost"], heavy["crushed"], heavy["dropped"]) == ("3", "1", "1", "0")
    assert float(heavy["mean_grip_force_n"]) == pytest.approx(3.0) and float(heavy["safety_margin_median"]) == 2.5
    assert rows[("p", "paper light")]["dropped"] == "1" and rows[("rule-based", "paper heavy")]["episodes"] == "1"
    assert "paper heavy" in capsys.readouterr().out
    assert main([str(a), "--by", "disturbance"]) == 0
    assert " pour " in capsys.readouterr().out


def test_groups_refuses_what_it_cannot_read_in_one_line(tmp_path, capsys):
    assert main([str(tmp_path / "missing.csv")]) == 2
    assert "missing.csv does not exist" in capsys.readouterr().err
    (tmp_path / "other.csv").write_text("a,b\n1,2\n")
    assert main([str(tmp_path / "other.csv")]) == 2
    assert "lacks the column(s) policy" in capsys.readouterr().err
    a = write(tmp_path / "a.csv", [["p", 1, "wood", 0.3, "none", "False", "False", "False", 1.0, 1.0]])
    assert main([str(a)]) == 2
    assert "material 'wood'" in capsys.readouterr().err
    out = tmp_path / "taken.csv"
    out.write_text("keep me")
    assert main([str(a), "--out", str(out)]) == 2 and out.read_text() == "keep me"
    assert main([str(write(tmp_path / "empty.csv", []))]) == 2
    assert "empty.csv holds no episodes" in capsys.readouterr().err
    bad = write(tmp_path / "bad.csv", [["p", 1, "metal", 0.3, "none", "False", "False", "False", "", 1.0]])
    assert main([str(bad)]) == 2
    assert "bad.csv line 2: mean_grip_force_n must be a number" in capsys.readouterr().err


def test_groups_refuses_one_episode_with_two_results(tmp_path):
    folder = tmp_path
    # The same policy, seed and cup, another outcome: two scenario sets or options, not one run.
    from eval.groups import GroupsError, read_episodes, unique_episodes

    a = write(folder / "a.csv", [["rule-based", 1, "paper", 0.2, "pour", "False", "False", "False", 2.0, 1.5]])
    b = write(folder / "b.csv", [["rule-based", 1, "paper", 0.2, "pour", "True", "False", "True", 2.0, 1.5]])
    with pytest.raises(GroupsError, match="a.csv and .*b.csv hold rule-based's episode of seed 1 with different results"):
        unique_episodes(read_episodes(a) + read_episodes(b))
    assert len(unique_episodes(read_episodes(a) + read_episodes(a))) == 1


def test_groups_by_the_strongest_knock_in_bins_of_2_n_by_hand(tmp_path, capsys):
    def rows_with(impulses):
        return [["p", i, "metal", 0.5, "impulse" if f else "pour", "False", "True" if f >= 16 else "False", "True" if f >= 16 else "False", 2.0, 1.5 + i, f]
                for i, f in enumerate(impulses)]  # fmt: skip

    path = tmp_path / "k.csv"
    with open(path, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(COLUMNS + ["max_impulse_n"])
        writer.writerows(rows_with([0.0, 5.0, 15.99, 16.0, 17.9, 4.0]))
    out = tmp_path / "groups.csv"
    assert main([str(path), "--by", "knock", "--out", str(out)]) == 0
    table = [(r["group"], r["episodes"], r["crushed"], r["safety_margin_median"]) for r in csv.DictReader(open(out))]
    # Lower edge in, upper edge out; sorted as numbers by the zero padding.
    assert table == [("04-06 N", "2", "0", "4.5"), ("14-16 N", "1", "0", "3.5"), ("16-18 N", "2", "2", "5.0"), ("no knock", "1", "0", "1.5")]
    capsys.readouterr()
    plain = write(tmp_path / "old.csv", [["p", 1, "metal", 0.5, "impulse", "False", "False", "False", 2.0, 1.5]])
    assert main([str(plain), "--by", "knock"]) == 2
    err = capsys.readouterr().err
    assert err == f"error: {plain} lacks the column max_impulse_n: --by knock needs an episodes.csv that python -m eval wrote\n"
