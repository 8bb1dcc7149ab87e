# Tests of the pfv module (owner fills in).
