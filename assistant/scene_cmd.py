"""``assistant scene``: write the scene graph the assistant sees, as JSON and as a picture."""
from __future__ import annotations

import sys
from pathlib import Path

from assistant.argtypes import OneLineParser, unit_float
from assistant.wiring import SceneSource, WiringError

__all__ = ["main"]


def main(argv: list[str] | None = None) -> int:
    p = OneLineParser(prog="assistant scene", description="Build the scene graph of a photo (or load a "
                                "scene file) and write it as JSON and as an annotated picture.")
    p.add_argument("--image", help="photo to detect objects in")
    p.add_argument("--scene", help="or a scene file (project JSON or Visual Genome)")
    p.add_argument("--image-id", help="image id in a scene file holding several images")
    p.add_argument("--score-min", type=unit_float, default=0.3, help="detector score threshold")
    p.add_argument("--class-score-min", action="append", default=[], metavar="CLASS=SCORE",
                   help="per-class detector threshold, e.g. 'dining table=0.2' (repeatable)")
    from perception.vision.choice import add_detector_arguments

    add_detector_arguments(p)
    p.add_argument("--json", help="write the scene graph here (project format; loads back with --scene)")
    p.add_argument("--png", help="write boxes, names and the relation list here (needs --image)")
    args = p.parse_args(argv)
    if (args.image is None) == (args.scene is None):
        print("assistant scene: expected --image FILE or --scene FILE", file=sys.stderr)
        return 2
    args.camera = None
    try:
        source = SceneSource(args)
        scene, image = source.next()
    except WiringError as exc:
        print(f"assistant scene: {exc}", file=sys.stderr)
        return 2
    # heavy (cv2): after the scene is built
    from perception.vision.annotate import AnnotateError, draw_scene_graph, outlines_by_object, write_png, write_scene_json

    detections = list(source.evidence.detections) if source.evidence is not None else []
    found_by = {k + 1: d.source for k, d in enumerate(detections) if d.source}  # object ids follow detection order

    if args.png and image is None:
        print("assistant scene: --png needs --image", file=sys.stderr)
        return 2
    try:
        if args.json:
            write_scene_json(scene, args.json)
        if args.png:
            write_png(args.png, draw_scene_graph(image, scene, outlines=outlines_by_object(detections), sources=found_by))
    except (AnnotateError, OSError) as exc:
        print(f"assistant scene: {exc}", file=sys.stderr)
        return 2
    print(f"{len(scene.objects)} objects, {len(scene.relations)} relations")
    for o in scene.objects:
        score = f" {o.score:.2f}" if o.score is not None else ""
        by = f" (found by {found_by[o.id]})" if o.id in found_by else ""
        print(f"  {o.id}: {' '.join((*o.attributes, o.name))}{score} at {[round(v) for v in o.box_xywh]}{by}")
    for r in scene.relations[:60]:
        print(f"  {scene.object(r.subject_id).name} #{r.subject_id} -{r.predicate}-> {scene.object(r.object_id).name} #{r.object_id}")
    if args.json:
        print(f"wrote {Path(args.json)}")
    return 0
