"""Words and pixels to scene graphs.

``perception`` itself holds the two graph models (:mod:`perception.scene`, the image scene graph;
:mod:`perception.language_graph`, the language scene graph), scene loaders and importers. Its two
wings do the work: :mod:`perception.language` (words -> language graph) and
:mod:`perception.vision` (pixels -> image scene graph; imported on use, it loads OpenCV models).
"""
from perception.language_graph import Edge, LanguageGraph, Node, Positional
from perception.loaders import SceneError, load_scene, scene_from_dict, scene_to_dict
from perception.language.parser import parse
from perception.scene import Relation, SceneGraph, SceneObject, iou

__all__ = ["SceneGraph", "SceneObject", "Relation", "iou", "load_scene", "scene_from_dict", "scene_to_dict",
           "SceneError", "parse", "LanguageGraph", "Node", "Edge", "Positional"]
