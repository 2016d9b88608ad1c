"""The rig's composition: which services run with which parameters (:mod:`.config`), and the
lockstep rig built from that (:mod:`.lockstep`)."""
