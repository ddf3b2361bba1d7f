"""Force components shared by the vessel models: hull series, restoring, rudders/fins."""
