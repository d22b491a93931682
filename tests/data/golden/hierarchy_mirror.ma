//Maya ASCII 2018 scene
//Name: hierarchy_mirror.ma
//Codeset: UTF-8
requires maya "2018";
currentUnit -l centimeter -a degree -t pal;
fileInfo "application" "sceneconv";
fileInfo "sceneconv.sourceScene" "golden.max";
fileInfo "sceneconv.sourceComment" "golden: a child listed before its parent, a mirrored node, smoothing groups";
createNode transform -n "Hull";
	addAttr -ci true -sn "aseName" -ln "aseName" -dt "string";
	setAttr ".aseName" -type "string" "Hull";
	setAttr ".t" -type "double3" 5 0 0;
	setAttr ".r" -type "double3" 0 90 0;
createNode locator -n "HullShape" -p "Hull";
	setAttr -k off ".v";
	setAttr ".lp" -type "double3" 0 0 0;
	setAttr ".los" -type "double3" 1 1 1;
createNode transform -n "Fin" -p "Hull";
	addAttr -ci true -sn "aseName" -ln "aseName" -dt "string";
	setAttr ".aseName" -type "string" "Fin";
	setAttr ".t" -type "double3" 0 10 -5;
	setAttr ".r" -type "double3" -180 90 0;
	setAttr ".s" -type "double3" -1 1 1;
createNode mesh -n "FinShape" -p "Fin";
	setAttr -k off ".v";
	setAttr -s 4 ".vt[0:3]"
		0 2 0
		4 2 0
		4 5 0
		0 5 0;
	setAttr -s 5 ".ed[0:4]"
		0 1 0
		0 2 1
		0 3 0
		1 2 0
		2 3 0;
	setAttr -s 2 -ch 6 ".fc[0:1]" -type "polyFaces" 
		f 3 -2 0 3
		f 3 1 4 -3;
select -ne :time1;
	setAttr ".o" 0;
createNode script -n "sceneConfigurationScriptNode";
	setAttr ".b" -type "string" "playbackOptions -min 0 -max 50 -ast 0 -aet 50 ";
	setAttr ".st" 6;
connectAttr "FinShape.iog" ":initialShadingGroup.dsm" -na;
// End of hierarchy_mirror.ma
