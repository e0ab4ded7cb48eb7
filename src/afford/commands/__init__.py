"""The command layer: load files through afford.io, call the domain, write outputs, render text."""
