"""FMU log messages, filed under the unit whose FMU logged them.

An FMI 2.0 logger callback is variadic; ctypes cannot receive the arguments, so fmpy's
native proxy (``fmpy.logging.addLoggerProxy``) formats the message in C and forwards it
to *one* process-wide Python callback: the one registered last. A callback per unit
therefore sends every message to the unit instantiated last (and leaves the proxy
pointing at a freed callback once that unit is gone). Instead every unit registers the
same callback, :data:`_ROUTER` (created once, never freed), and hands its FMU a distinct
``componentEnvironment`` token; the callback files each message in the
:class:`MessageLog` of that token. Messages from FMUs instantiated with fmpy's default
callbacks (``componentEnvironment`` NULL) still go to fmpy's printer.
"""

from __future__ import annotations

import ctypes
import itertools
import weakref
from collections import deque

__all__ = ["MessageLog", "callbacks_for"]

_TOKENS = itertools.count(1)
# token -> log of a live unit; weak, so a forgotten unit does not stay alive through here
_LOGS: "weakref.WeakValueDictionary[int, MessageLog]" = weakref.WeakValueDictionary()


class MessageLog:
    """The last ``keep`` messages one FMU instance logged, oldest first."""

    def __init__(self, keep: int = 20) -> None:
        self.token = next(_TOKENS)
        self.messages: deque[str] = deque(maxlen=keep)
        _LOGS[self.token] = self

    def last(self) -> str:
        return self.messages[-1] if self.messages else ""


def _route(env, instance, status, category, message) -> None:
    log = _LOGS.get(env) if env else None
    if log is None:
        from fmpy.fmi2 import printLogMessage

        printLogMessage(env, instance, status, category, message)
        return
    text = message.decode("utf-8", "replace").strip() if message else ""
    if text:
        log.messages.append(text)


def _router():
    from fmpy.fmi2 import fmi2CallbackLoggerTYPE

    global _ROUTER
    if _ROUTER is None:
        _ROUTER = fmi2CallbackLoggerTYPE(_route)
    return _ROUTER


_ROUTER = None  # the one ctypes logger, made on first use and kept for the process


def callbacks_for(log: MessageLog):
    """An ``fmi2CallbackFunctions`` whose logger files messages in ``log``. The FMU keeps
    a pointer to it: the caller must keep the structure alive as long as the instance."""
    from fmpy import calloc, free
    from fmpy.fmi2 import (
        fmi2CallbackAllocateMemoryTYPE,
        fmi2CallbackFreeMemoryTYPE,
        fmi2CallbackFunctions,
    )

    cb = fmi2CallbackFunctions()
    cb.logger = _router()
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    cb.componentEnvironment = ctypes.c_void_p(log.token)
    try:
        from fmpy.logging import addLoggerProxy

        addLoggerProxy(ctypes.byref(cb))  # cb.logger := the C proxy, which calls _ROUTER
    except Exception:
        pass  # no proxy for this platform: messages arrive unformatted, still routed
    return cb
