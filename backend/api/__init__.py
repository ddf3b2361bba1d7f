"""The REST service: FastAPI app, one router per resource, ``convert.py`` the one seam to the physics."""
