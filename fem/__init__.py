"""fem — explicit element-deletion FE model in dolfinx for the cutting scene.

Behind an import wall: importing ``fem`` does not import dolfinx; the modules that need it
import it themselves (``from mpi4py import MPI`` first: the dolfinx wheel needs libmpi loaded).
"""
