"""The built-in policies, one module each (``POLICY`` is its class); the interface and the
registry are in :mod:`dialogue.policy`.

* ``default`` (:mod:`.default`): whole-command scoring, positional words from boxes, Algorithm 3
  phrases, many candidates narrowed by colour or position first.
* ``paper`` (:mod:`.paper`): Algorithm 1 of the IGSG paper as written, candidate edges as the scene
  graph states them.
* ``ingress`` (:mod:`.ingress`): an INGRESS/INVIGORATE-like baseline, one candidate at a time.
"""
from dialogue.policies.base import BasePolicy

__all__ = ["BasePolicy"]
