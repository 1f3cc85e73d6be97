"""The physics role of the co-simulation: scenes (:mod:`.scenes`), robot handles
(:mod:`.robot`), the stepped world (:mod:`.world`), differential IK (:mod:`.ik`), motions
(:mod:`.control`) and geometry read from the state (:mod:`.geometry`)."""
