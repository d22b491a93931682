//Maya ASCII 2018 scene
//Name: exporter_variants.ma
//Codeset: UTF-8
requires maya "2018";
currentUnit -l centimeter -a degree -t ntsc;
fileInfo "application" "sceneconv";
fileInfo "sceneconv.sourceComment" "golden: exporter variants (no SCENE, no NODE_TM, faces without colon or AB/BC/CA, smoothing 0 and empty, a name Maya cannot use, CRLF)";
createNode transform -n "my_box__1";
	addAttr -ci true -sn "aseName" -ln "aseName" -dt "string";
	setAttr ".aseName" -type "string" "my box #1";
createNode mesh -n "my_box__1Shape" -p "my_box__1";
	setAttr -k off ".v";
	setAttr -s 4 ".vt[0:3]"
		0 0 0
		2.5 0 0
		2.5 0 -2.5
		0 0 -2.5;
	setAttr -s 5 ".ed[0:4]"
		0 1 0
		0 2 0
		0 3 0
		1 2 0
		2 3 0;
	setAttr -s 2 -ch 6 ".fc[0:1]" -type "polyFaces" 
		f 3 0 3 -2
		f 3 1 4 -3;
createNode transform -n "my_box__1_1";
	addAttr -ci true -sn "aseName" -ln "aseName" -dt "string";
	setAttr ".aseName" -type "string" "my box #1";
createNode mesh -n "my_box__1_1Shape" -p "my_box__1_1";
	setAttr -k off ".v";
	setAttr -s 3 ".vt[0:2]"
		0 1 0
		1 1 0
		0 1 -1;
	setAttr -s 3 ".ed[0:2]"
		0 1 0
		0 2 0
		1 2 0;
	setAttr -s 1 -ch 3 ".fc[0:0]" -type "polyFaces" 
		f 3 0 2 -2;
select -ne :time1;
	setAttr ".o" 0;
createNode script -n "sceneConfigurationScriptNode";
	setAttr ".b" -type "string" "playbackOptions -min 0 -max 100 -ast 0 -aet 100 ";
	setAttr ".st" 6;
connectAttr "my_box__1Shape.iog" ":initialShadingGroup.dsm" -na;
connectAttr "my_box__1_1Shape.iog" ":initialShadingGroup.dsm" -na;
// End of exporter_variants.ma
