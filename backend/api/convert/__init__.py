"""The seam between ``shared_models`` (degrees, API names) and ``backend.ships`` (SI, radians): one module
per resource, mirroring ``backend/api/routes/``. Each module turns a request into physics calls (inside
``errors.physics`` with its table of field names, the one translation of the physics' refusals) and the
result into a response body. Nothing here knows about HTTP beyond :class:`backend.api.errors.ApiError`.
"""
