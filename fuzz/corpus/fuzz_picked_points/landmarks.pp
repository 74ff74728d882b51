<!DOCTYPE PickedPoints>
<PickedPoints>
 <DocumentData><User name="x"/></DocumentData>
 <point active="1" name="aPCL" x="0.0088" y="-0.0164" z="0.0081"/>
 <point active="0" name="off" x="0" y="0" z="0"/>
 <point z="3" name="pPCL" y="4" active="1" x="5"/>
</PickedPoints>
