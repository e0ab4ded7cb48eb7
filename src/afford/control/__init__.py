"""afford.control: controllers that turn measured numbers into wheel commands, with no simulator.

:mod:`afford.control.move` is the controller of the move behaviours (rotate in place, drive
straight, stop when stuck, tipped or fallen); :mod:`afford.control.attitude` the angles it reads.
"""
