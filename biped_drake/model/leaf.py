"""The base of the package's Python Systems: a pydrake LeafSystem the simulator does not ask, through
Python, for witness functions at every step."""

from __future__ import annotations

from pydrake.systems.framework import LeafSystem


class PyLeafSystem(LeafSystem):
    """A LeafSystem with no witness functions, known as such to pybind11.

    After every discrete or unrestricted update (every plant step) the simulator gathers the
    diagram's witness functions, and pydrake's trampoline looks a Python System's override of
    `DoGetWitnessFunctions` up each time: an attribute lookup that fails, several microseconds
    per System per step. pybind11 remembers a method that is a C++ function as "not overridden"
    and stops looking; the class attribute below is such a function, never called, so the C++
    default (no witness functions) runs at once. A subclass that has witness functions overrides
    `DoGetWitnessFunctions` in Python as usual."""

    DoGetWitnessFunctions = LeafSystem.GetWitnessFunctions
