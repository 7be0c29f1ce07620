"""Checks an XDMF series written by examples/write_field.rs with VTK's XDMF reader (the one
behind ParaView's "XDMF Reader"): every array must sit at the positions of the analytic
function it sampled.

    pip install vtk numpy
    target/release/examples/write_field OUT && python examples/xdmf_check.py OUT/fields.xmf

Prints the largest deviation per mesh at t = 0.1 s (step 1, field scaled by 2).
"""
import sys, numpy as np
from vtkmodules.vtkIOXdmf2 import vtkXdmfReader
from vtkmodules.vtkFiltersCore import vtkCellCenters
from vtkmodules.util.numpy_support import vtk_to_numpy
r = vtkXdmfReader(); r.SetFileName(sys.argv[1]); r.UpdateInformation(); r.UpdateTimeStep(0.1)
out = r.GetOutputDataObject(0)
W, H = 150e-6, 100e-6
f = lambda x, y: (np.sin(2*np.pi*x/W)*np.cos(np.pi*y/H) + x/W) * 2.0
for k in range(out.GetNumberOfBlocks()):
    b = out.GetBlock(k); name = out.GetMetaData(k).Get(out.NAME())
    if b.GetClassName() != 'vtkRectilinearGrid': continue
    if name.startswith('cell'):
        cc = vtkCellCenters(); cc.SetInputData(b); cc.Update()
        pts = vtk_to_numpy(cc.GetOutput().GetPoints().GetData()); v = vtk_to_numpy(b.GetCellData().GetArray(0))
    else:
        pts = np.array([b.GetPoint(i) for i in range(b.GetNumberOfPoints())]); v = vtk_to_numpy(b.GetPointData().GetArray(0))
    print(name, "max |value - f(position)| =", np.abs(v - f(pts[:,0], pts[:,1])).max())
