"""Accelerated pavement testing (APT) facility: static design sums and trolley dynamics.

Seed paper: "Multi-body dynamic modelling of the expected performance of accelerated
pavement testing facilities" (IJMC 8(2), 2007), equations 1-15 and figures 5-17.

- :mod:`tasks.apt.static`: closed-form power balance and regulation diagrams (eqs. 1-15).
- :mod:`tasks.apt.trolley`: reduced multibody model of one loading trolley (scipy ODE),
  standing in for the paper's ADAMS model.
- :mod:`tasks.apt.shaft`: loads of the four arms on the central (motor) shaft (fig. 14),
  composed from one trolley's steady history.
"""
