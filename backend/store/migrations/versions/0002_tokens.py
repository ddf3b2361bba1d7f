"""The creators' tokens: a study's delete token and a job's cancel token, as SHA-256 digests.

Revision ID: 0002
Revises: 0001
Create Date: 2026-12-22
"""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0002"
down_revision = "0001"
branch_labels = None
depends_on = None


def upgrade() -> None:
    # nullable: what was stored before has no token, and only the admin token may delete or cancel it
    op.add_column("studies", sa.Column("delete_token_sha256", sa.String(64), nullable=True))
    op.add_column("jobs", sa.Column("cancel_token_sha256", sa.String(64), nullable=True))


def downgrade() -> None:
    with op.batch_alter_table("jobs") as batch:
        batch.drop_column("cancel_token_sha256")
    with op.batch_alter_table("studies") as batch:
        batch.drop_column("delete_token_sha256")
