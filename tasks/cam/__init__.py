"""Cam transmissions (IJMC 8(2) 2007, 'A characterization of cam transmissions through
identification of lumped parameters'): LARM cam-follower model (fig. 7, eq. 17-18), Brescia
indexing cam (fig. 4, eq. 14-15) and the 8-step lumped-parameter identification procedure
(section 5) run on virtual experiments."""
