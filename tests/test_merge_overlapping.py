"""perception.scene.merge_overlapping: the numpy path (many items) merges exactly as the pairwise
one (few items), on random boxes, integer and float, with and without a ``same`` test."""
from __future__ import annotations

from hypothesis import given, settings, strategies as st

import perception.scene as scene

coords = st.one_of(st.integers(0, 400), st.floats(0, 400, allow_nan=False))
sizes = st.one_of(st.integers(0, 150), st.floats(0, 150, allow_nan=False))
item = st.tuples(st.sampled_from("abc"), st.tuples(coords, coords, sizes, sizes))


@settings(max_examples=60, deadline=None)
@given(items=st.lists(item, min_size=0, max_size=90), iou_min=st.sampled_from([0.0, 0.3, 0.5, 0.7, 1.0]),
       by_class=st.booleans())
def test_the_numpy_path_merges_as_the_pairwise_path(items, iou_min, by_class):
    same = (lambda a, b: a[0] == b[0]) if by_class else (lambda a, b: True)
    saved = scene._VECTOR_FROM
    try:
        scene._VECTOR_FROM = 10 ** 9
        pairwise = scene.merge_overlapping(items, lambda i: i[1], same, iou_min)
        scene._VECTOR_FROM = -1
        vectorised = scene.merge_overlapping(items, lambda i: i[1], same, iou_min)
    finally:
        scene._VECTOR_FROM = saved
    assert vectorised == pairwise


def test_duplicates_of_one_box_merge_into_the_first_and_others_stay():
    boxes = [("cup", (10, 10, 50, 50))] * 30 + [("cup", (300, 300, 40, 40)), ("bowl", (10, 10, 50, 50))]
    kept = scene.merge_overlapping(boxes, lambda i: i[1], lambda a, b: a[0] == b[0], 0.5)
    assert [(k, len(m)) for k, m in kept] == [(boxes[0], 29), (boxes[30], 0), (boxes[31], 0)]
