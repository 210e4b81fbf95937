"""The ImageNet region classifier (EfficientNet-Lite2 from PyPI, run for real) and the nouns it covers."""
from __future__ import annotations

import cv2
import numpy as np
import pytest

from conftest import SHARED, need_shared
from perception.vision.classifier import (ClassifierError, RegionClassifier, crop_for_classifier, imagenet_kin,
                                   imagenet_lemmas, imagenet_wnids, locate_classifier_weights)

TABLE_LAMP = "n04380533"


@pytest.fixture(scope="module")
def classifier():
    return RegionClassifier(batch_size=2)


def test_class_list_is_imagenet_1k_in_order():
    wnids = imagenet_wnids()
    assert len(wnids) == 1000 and wnids[0] == "n01440764" and wnids == tuple(sorted(wnids))
    assert imagenet_lemmas()[wnids.index(TABLE_LAMP)][0] == "table lamp"


def test_kin_connects_spoken_nouns_to_imagenet_kinds():
    from perception.language.words import default_words

    wn = default_words().wordnet
    lamp = {imagenet_wnids()[i] for i in imagenet_kin("lamp", wn)}
    assert TABLE_LAMP in lamp
    assert {imagenet_lemmas()[i][0] for i in imagenet_kin("heater", wn)} >= {"space heater"}
    assert {imagenet_lemmas()[i][0] for i in imagenet_kin("cushion", wn)} == {"pillow"}  # a synonym's kin
    assert imagenet_kin("cork board", wn) == frozenset() and imagenet_kin("", wn) == frozenset()


def test_crops_are_square_rgb_and_stay_inside(classifier):
    img = np.zeros((100, 300, 3), np.uint8)
    img[:, :150] = (255, 0, 0)  # blue in BGR
    crop = crop_for_classifier(img, (10, 10, 40, 80))
    assert crop.shape == (260, 260, 3) and crop[130, 130, 2] == 255  # RGB: blue is the last channel
    crop = crop_for_classifier(img, (290, 95, 50, 50))  # partly outside: clipped, still a crop
    assert crop.shape == (260, 260, 3)


def test_probabilities_are_batched_and_deterministic(classifier):
    img = np.full((240, 320, 3), 200, np.uint8)
    cv2.circle(img, (100, 120), 50, (0, 0, 220), -1)
    boxes = [(40, 60, 120, 120), (180, 20, 120, 200), (0, 0, 320, 240)]
    p = classifier.probabilities(img, boxes)
    assert p.shape == (3, 1000) and np.allclose(p.sum(axis=1), 1.0, atol=1e-4)
    assert np.allclose(p, classifier.probabilities(img, boxes), atol=1e-6)
    assert np.allclose(p[1], classifier.probabilities(img, boxes[1:2])[0], atol=1e-5)  # batch-independent
    top = classifier.classify(img, boxes[:1], k=3)[0]
    assert len(top) == 3 and top[0].prob >= top[1].prob >= top[2].prob and top[0].wnid.startswith("n")
    assert classifier.probabilities(img, []).shape == (0, 1000)


def test_names_a_heater_in_a_photo(classifier):
    img = cv2.imread(str(need_shared(SHARED / "data" / "vg" / "images" / "5.jpg")))
    top = classifier.classify(img, [(421, 529, 113, 69)], k=5)[0]  # VG object 1060378, "heater"
    assert "space heater" in [t.name for t in top]


def test_missing_weights_say_how_to_fix(tmp_path):
    with pytest.raises(ClassifierError, match="not found"):
        locate_classifier_weights(tmp_path / "none.pth")
    bad = tmp_path / "bad.pth"
    bad.write_bytes(b"not a model")
    with pytest.raises(ClassifierError, match="cannot load classifier weights"):
        RegionClassifier(bad)
    assert locate_classifier_weights().suffix == ".pth"


def test_classifying_leaves_torch_threads_as_they_were():
    import torch

    before = torch.get_num_threads()
    one = RegionClassifier(threads=1)
    img = np.full((120, 160, 3), 90, np.uint8)
    p1 = one.probabilities(img, [(10, 10, 60, 60)])
    assert torch.get_num_threads() == before
    p2 = RegionClassifier(threads=None).probabilities(img, [(10, 10, 60, 60)])
    assert np.allclose(p1, p2, atol=1e-5)  # the thread count changes the time, not the answer
    with pytest.raises(ValueError, match="threads"):
        RegionClassifier(threads=0)
