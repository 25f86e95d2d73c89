"""The execution and its parts: ``execution`` (steps time, calls the observers and
manipulators), ``node`` and ``plan`` (the batches), ``initialization``, ``algorithm`` (the
registry of fixed-step algorithms), ``observers`` (the extension points), ``view`` (what
they see), ``recorder`` and ``manipulators`` (the defaults), ``results`` and ``run_record``
(the files), ``ending`` and ``signals`` (how a run ends)."""
