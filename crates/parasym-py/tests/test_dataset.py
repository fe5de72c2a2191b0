"""Arrays in and out, pandas and files, and the typed errors for bad arrays."""

import numpy as np
import pandas as pd
import pytest

import parasym
from conftest import cannon_manifest


def arrays(n=6):
    rng = np.random.default_rng(0)
    skill = np.array([0, 1] * (n // 2))
    theta = np.where(skill[:, None] == 0, rng.uniform(0, 1, (n, 1)), np.nan)
    s = np.column_stack([rng.uniform(4.9, 5.1, n), (np.arange(n) % 2).astype(float)])
    s_next = s + 1.0
    return dict(
        episode=np.arange(n) // 2,
        step=np.arange(n) % 2,
        skill=skill,
        theta=theta,
        s=s,
        s_next=s_next,
        reward=-np.ones(n),
        executed=np.ones(n, dtype=bool),
    )


def test_arrays_in_and_out_match_the_csv_reader(tmp_path):
    m = cannon_manifest()
    a = arrays()
    d = parasym.Dataset.from_arrays(**a, manifest=m)
    assert len(d) == 6
    path = tmp_path / "d.csv"
    d.write_csv(path)
    back = parasym.read_csv(path, m)
    for f in ["episodes", "steps", "skill_ids", "states", "next_states", "rewards", "executed"]:
        np.testing.assert_array_equal(getattr(d, f)(), getattr(back, f)())
    np.testing.assert_array_equal(d.theta(), back.theta())  # NaN where a skill has no θ
    np.testing.assert_array_equal(d.states(), a["s"])
    np.testing.assert_array_equal(d.theta()[::2], a["theta"][::2])
    assert np.isnan(d.theta()[1::2]).all()
    assert d.skill_names()[:2] == ["fire", "lift"]
    # Skill names in, and MessagePack, give the same table.
    by_name = parasym.Dataset.from_arrays(**{**a, "skill": np.array(["fire", "lift"] * 3)}, manifest=m)
    np.testing.assert_array_equal(by_name.skill_ids(), d.skill_ids())
    d.write_msgpack(tmp_path / "d.msgpack")
    mp = parasym.read_msgpack(tmp_path / "d.msgpack")
    np.testing.assert_array_equal(mp.next_states(), d.next_states())
    assert mp.manifest == m


def test_pandas_in_the_csv_layout_matches_the_csv_reader(tmp_path):
    m = cannon_manifest()
    d = parasym.Dataset.from_arrays(**arrays(), manifest=m)
    path = tmp_path / "d.csv"
    d.write_csv(path)
    df = pd.read_csv(path)
    from_df = parasym.Dataset.from_pandas(df, m)
    back = parasym.read_csv(path, m)
    np.testing.assert_array_equal(from_df.states(), back.states())
    np.testing.assert_array_equal(from_df.theta(), back.theta())
    np.testing.assert_array_equal(from_df.skill_ids(), back.skill_ids())
    # ... and the columns come back out in the same layout.
    again = parasym.Dataset.from_pandas(pd.DataFrame(d.columns()), m)
    np.testing.assert_array_equal(again.next_states(), d.next_states())


def test_a_wrong_length_names_the_array():
    a = arrays()
    a["reward"] = a["reward"][:-1]
    with pytest.raises(parasym.DatasetError) as e:
        parasym.Dataset.from_arrays(**a, manifest=cannon_manifest())
    assert e.value.field == "reward"
    assert "5 rows" in str(e.value)


def test_nan_names_the_row_and_column():
    a = arrays()
    a["s_next"][3, 1] = np.nan
    with pytest.raises(parasym.DatasetError) as e:
        parasym.Dataset.from_arrays(**a, manifest=cannon_manifest())
    assert e.value.row == 3
    assert e.value.field == "s'.target.down"
    assert isinstance(e.value, parasym.ParasymError)


def test_unknown_skill_names_the_row():
    a = arrays()
    a["skill"] = np.array(["fire", "lift", "fire", "lift", "jump", "lift"])
    with pytest.raises(parasym.DatasetError) as e:
        parasym.Dataset.from_arrays(**a, manifest=cannon_manifest())
    assert (e.value.row, e.value.field) == (4, "skill")
    assert "jump" in str(e.value)
    a["skill"] = np.array([0, 1, 0, 7, 0, 1])
    with pytest.raises(parasym.DatasetError) as e:
        parasym.Dataset.from_arrays(**a, manifest=cannon_manifest())
    assert e.value.row == 3


def test_theta_out_of_bounds_names_the_row_and_dimension():
    a = arrays()
    a["theta"][2, 0] = 1.5
    with pytest.raises(parasym.DatasetError) as e:
        parasym.Dataset.from_arrays(**a, manifest=cannon_manifest())
    assert (e.value.row, e.value.field) == (2, "theta0")


def test_the_csv_reader_error_has_file_line_and_column(tmp_path):
    m = cannon_manifest()
    path = tmp_path / "bad.csv"
    parasym.Dataset.from_arrays(**arrays(), manifest=m).write_csv(path)
    lines = path.read_text().splitlines()
    fields = lines[3].split(",")
    col = lines[0].split(",").index("s.target.x")
    fields[col] = "abc"
    lines[3] = ",".join(fields)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(parasym.DatasetError) as e:
        parasym.read_csv(path, m)
    assert e.value.file == str(path)
    assert (e.value.line, e.value.column, e.value.field) == (4, col + 1, "s.target.x")
    assert len(e.value.errors) == 1


def test_manifest_round_trip(tmp_path):
    m = cannon_manifest()
    m.write(tmp_path / "m.json")
    assert parasym.Manifest.read(tmp_path / "m.json") == m
    assert parasym.Manifest.from_json(m.to_json()).skills == m.skills
    assert m.theta_dim == 1
    with pytest.raises(parasym.DatasetError):
        parasym.Manifest(["a", "a"], [("x", [])])
