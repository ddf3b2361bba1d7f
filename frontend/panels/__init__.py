"""One module per GUI panel; each builds its handles and wires them to the session."""
