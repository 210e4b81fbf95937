"""Words and pixels to scene graphs: the scene graph model, loaders, the language parser, the
lexicon, and (imported on use, they load OpenCV models) the detector, image scene graph builder,
camera sources, importers and pictures in ``perception.detector``, ``perception.image_graph``,
``perception.camera``, ``perception.importers`` and ``perception.annotate``."""
from .language import Edge, LanguageGraph, Node, Positional
from .loaders import SceneError, load_scene, scene_from_dict, scene_to_dict
from .parser import parse
from .scene import Relation, SceneGraph, SceneObject, iou

__all__ = ["SceneGraph", "SceneObject", "Relation", "iou", "load_scene", "scene_from_dict", "scene_to_dict",
           "SceneError", "parse", "LanguageGraph", "Node", "Edge", "Positional"]
