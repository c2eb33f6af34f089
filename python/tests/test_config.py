import copy
import pickle
import re

import pytest

import form


def test_defaults_match_the_paper():
    c = form.Config()
    assert c.neighbor_points == 5 and c.num_sectors == 6 and c.planar_threshold == 1.0
    assert c.planar_feats_per_sector == 50 and c.point_feats_per_sector == 3
    assert c.max_dist_matching == 0.8 and c.max_num_keyscans == 50 and c.max_num_recent_scans == 10
    assert c.num_threads == 0 and c.disable_smoothing is False


def test_every_yaml_parameter_is_an_attribute():
    # The YAML writer lists every parameter of form::Config; the binding must expose each one.
    yaml_keys = re.findall(r"^([a-z_]+):", form.Config().to_yaml(), flags=re.M)
    assert yaml_keys, "no keys in to_yaml()"
    assert sorted(yaml_keys) == sorted(form.Config.parameter_names())
    assert sorted(form.Config().to_dict()) == sorted(yaml_keys)
    for k in yaml_keys:
        assert hasattr(form.Config(), k)


def test_kwargs_yaml_round_trip(tmp_path):
    c = form.Config(num_threads=1, radius=1.5, disable_smoothing=True, max_num_keyscans=7)
    assert c.radius == 1.5 and c.num_threads == 1 and c.disable_smoothing is True
    assert form.Config.from_yaml(c.to_yaml()) == c
    path = tmp_path / "c.yaml"
    c.save(path)
    assert form.Config.load(path) == c
    assert pickle.loads(pickle.dumps(c)) == c
    assert copy.deepcopy(c) == c
    assert "radius=1.5" in repr(c)
    assert c.replace(radius=2.0).radius == 2.0 and c.radius == 1.5
    assert form.Config.from_dict(c.to_dict()) == c


def test_strict_types_and_unknown_names():
    with pytest.raises(TypeError, match="unknown parameter 'nope'"):
        form.Config(nope=1)
    with pytest.raises(TypeError, match="Config.num_threads: expected int, got float"):
        form.Config(num_threads=1.5)
    with pytest.raises(TypeError, match="Config.disable_smoothing: expected bool, got int"):
        form.Config(disable_smoothing=1)
    c = form.Config()
    c.radius = 2  # an int is a fine float
    assert c.radius == 2.0
    with pytest.raises(TypeError):
        c.radius = "big"


def test_validate_raises_form_error():
    with pytest.raises(form.Error) as e:
        form.Config(num_sectors=0).validate()
    assert "num_sectors" in str(e.value)
    assert isinstance(e.value, RuntimeError)
    with pytest.raises(form.Error, match="num_sectors"):
        form.Estimator(form.Config(num_sectors=0))


def test_yaml_errors_name_the_key(tmp_path):
    with pytest.raises(form.Error, match="bogus"):
        form.Config.from_yaml("bogus: 3\n")
    with pytest.raises(form.Error, match="missing.yaml"):
        form.Config.load(tmp_path / "missing.yaml")
