"""The old name of ``cukekin.model._ik_options``, for pickles: the options.

A pickle names the module that defined its classes and functions; those made
before the IK results, options and numerical solver moved to the model layer
name ``cukekin.ik._options`` and load through these re-exports (new ones name the
model's module).
"""

from ..model._ik_options import IK_DEFAULTS, IKOptions

__all__ = ["IK_DEFAULTS", "IKOptions"]
