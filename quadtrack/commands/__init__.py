"""The ``quadtrack`` sub-commands, one module per group, each adding its parsers with
``add_commands(sub)``: :mod:`.fmus` (build, validate, info), :mod:`.run` (run, view),
:mod:`.outputs` (plot, compare, animate), :mod:`.interop` (export-ssp), :mod:`.campaign`
(sweep). :mod:`.parser` builds the whole command line from them; :mod:`.options` holds what
they share. The entry point and its failure protocol are :mod:`quadtrack.cli`."""
