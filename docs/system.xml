<?xml version="1.0" ?>
<rts:RtsProfile xmlns:rts="http://www.openrtp.org/namespaces/rts" xmlns:rtsExt="http://www.openrtp.org/namespaces/rts_ext" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" rts:id="RTSystem:rh-handctrlwrapper:RHGripperDemo:1.0" rts:abstract="RH_HandCtrlWrapper with the simulated RH unit and the RMRC stand-in (rh-demo / make demo runs it)" rts:creationDate="2026-01-01T00:00:00" rts:updateDate="2026-01-01T00:00:00" rts:version="0.2">
    <rts:Components xsi:type="rtsExt:component_ext" rts:id="RTC:rh-handctrlwrapper:Manipulator:RH_HandCtrlWrapper:1.0.0" rts:pathUri="127.0.0.1:2809/RH_HandCtrlWrapper0.rtc" rts:activeConfigurationSet="default" rts:instanceName="RH_HandCtrlWrapper0" rts:compositeType="None" rts:isRequired="true" rtsExt:visible="true">
        <rts:DataPorts xsi:type="rtsExt:dataport_ext" rts:name="JointVel" rtsExt:visible="true"/>
        <rts:DataPorts xsi:type="rtsExt:dataport_ext" rts:name="ThPos" rtsExt:visible="true"/>
        <rts:DataPorts xsi:type="rtsExt:dataport_ext" rts:name="Th" rtsExt:visible="true"/>
        <rts:DataPorts xsi:type="rtsExt:dataport_ext" rts:name="JointGripVel" rtsExt:visible="true"/>
        <rts:DataPorts xsi:type="rtsExt:dataport_ext" rts:name="GripperStatus" rtsExt:visible="true"/>
        <rts:DataPorts xsi:type="rtsExt:dataport_ext" rts:name="GripperState" rtsExt:visible="true"/>
        <rts:ServicePorts xsi:type="rtsExt:serviceport_ext" rts:name="ComRHHandWrap"/>
        <rts:ServicePorts xsi:type="rtsExt:serviceport_ext" rts:name="Gripper"/>
        <rts:ServicePorts xsi:type="rtsExt:serviceport_ext" rts:name="ManipulatorCommonInterface_Middle"/>
        <rts:ServicePorts xsi:type="rtsExt:serviceport_ext" rts:name="ManipulatorCommonInterface_Common"/>
        <rts:ConfigurationSets rts:id="default">
            <rts:ConfigurationData rts:name="jointvel_timeout" rts:data="0.5"/>
            <rts:ConfigurationData rts:name="width_timeout" rts:data="0.5"/>
        </rts:ConfigurationSets>
        <rts:ExecutionContexts xsi:type="rtsExt:execution_context_ext" rts:id="0" rts:kind="PERIODIC" rts:rate="1000.0"/>
        <rtsExt:Location rtsExt:x="0" rtsExt:y="0" rtsExt:height="0" rtsExt:width="0" rtsExt:direction="down"/>
    </rts:Components>
    <rts:Components xsi:type="rtsExt:component_ext" rts:id="RTC:rh-handctrlwrapper:Simulator:RHUnitSim:1.0.0" rts:pathUri="127.0.0.1:2809/RHUnitSim0.rtc" rts:activeConfigurationSet="default" rts:instanceName="RHUnitSim0" rts:compositeType="None" rts:isRequired="true" rtsExt:visible="true">
        <rts:DataPorts xsi:type="rtsExt:dataport_ext" rts:name="JointGripVel" rtsExt:visible="true"/>
        <rts:DataPorts xsi:type="rtsExt:dataport_ext" rts:name="ThPos" rtsExt:visible="true"/>
        <rts:ConfigurationSets rts:id="default">
            <rts:ConfigurationData rts:name="command_timeout" rts:data="0.5"/>
            <rts:ConfigurationData rts:name="object_width" rts:data="0.03"/>
            <rts:ConfigurationData rts:name="width" rts:data="0.07"/>
        </rts:ConfigurationSets>
        <rts:ExecutionContexts xsi:type="rtsExt:execution_context_ext" rts:id="0" rts:kind="PERIODIC" rts:rate="1000.0"/>
        <rtsExt:Location rtsExt:x="0" rtsExt:y="0" rtsExt:height="0" rtsExt:width="0" rtsExt:direction="down"/>
    </rts:Components>
    <rts:Components xsi:type="rtsExt:component_ext" rts:id="RTC:rh-handctrlwrapper:Simulator:RMRCStandIn:1.0.0" rts:pathUri="127.0.0.1:2809/RMRCStandIn0.rtc" rts:activeConfigurationSet="default" rts:instanceName="RMRCStandIn0" rts:compositeType="None" rts:isRequired="true" rtsExt:visible="true">
        <rts:DataPorts xsi:type="rtsExt:dataport_ext" rts:name="Th" rtsExt:visible="true"/>
        <rts:DataPorts xsi:type="rtsExt:dataport_ext" rts:name="JointVel" rtsExt:visible="true"/>
        <rts:ConfigurationSets rts:id="default">
            <rts:ConfigurationData rts:name="pattern" rts:data="sine"/>
        </rts:ConfigurationSets>
        <rts:ExecutionContexts xsi:type="rtsExt:execution_context_ext" rts:id="0" rts:kind="PERIODIC" rts:rate="100.0"/>
        <rtsExt:Location rtsExt:x="0" rtsExt:y="0" rtsExt:height="0" rtsExt:width="0" rtsExt:direction="down"/>
    </rts:Components>
    <rts:DataPortConnectors xsi:type="rtsExt:dataport_connector_ext" rts:connectorId="JointVel_JointVel" rts:name="JointVelJointVel" rts:dataType="IDL:RTC/TimedDoubleSeq:1.0" rts:interfaceType="corba_cdr" rts:dataflowType="push" rts:subscriptionType="new">
        <rts:sourceDataPort rts:componentId="RTC:rh-handctrlwrapper:Simulator:RMRCStandIn:1.0.0" rts:instanceName="RMRCStandIn0" xsi:type="rtsExt:target_port_ext" rts:portName="RMRCStandIn0.JointVel">
            <rtsExt:Properties rtsExt:name="COMPONENT_PATH_ID" rtsExt:value="127.0.0.1:2809/RMRCStandIn0.rtc"/>
        </rts:sourceDataPort>
        <rts:targetDataPort rts:componentId="RTC:rh-handctrlwrapper:Manipulator:RH_HandCtrlWrapper:1.0.0" rts:instanceName="RH_HandCtrlWrapper0" xsi:type="rtsExt:target_port_ext" rts:portName="RH_HandCtrlWrapper0.JointVel">
            <rtsExt:Properties rtsExt:name="COMPONENT_PATH_ID" rtsExt:value="127.0.0.1:2809/RH_HandCtrlWrapper0.rtc"/>
        </rts:targetDataPort>
        <rtsExt:Properties rtsExt:name="dataport.data_type" rtsExt:value="IDL:RTC/TimedDoubleSeq:1.0"/>
        <rtsExt:Properties rtsExt:name="dataport.dataflow_type" rtsExt:value="push"/>
        <rtsExt:Properties rtsExt:name="dataport.interface_type" rtsExt:value="corba_cdr"/>
        <rtsExt:Properties rtsExt:name="dataport.subscription_type" rtsExt:value="new"/>
    </rts:DataPortConnectors>
    <rts:DataPortConnectors xsi:type="rtsExt:dataport_connector_ext" rts:connectorId="Th_Th" rts:name="ThTh" rts:dataType="IDL:RTC/TimedDoubleSeq:1.0" rts:interfaceType="corba_cdr" rts:dataflowType="push" rts:subscriptionType="new">
        <rts:sourceDataPort rts:componentId="RTC:rh-handctrlwrapper:Manipulator:RH_HandCtrlWrapper:1.0.0" rts:instanceName="RH_HandCtrlWrapper0" xsi:type="rtsExt:target_port_ext" rts:portName="RH_HandCtrlWrapper0.Th">
            <rtsExt:Properties rtsExt:name="COMPONENT_PATH_ID" rtsExt:value="127.0.0.1:2809/RH_HandCtrlWrapper0.rtc"/>
        </rts:sourceDataPort>
        <rts:targetDataPort rts:componentId="RTC:rh-handctrlwrapper:Simulator:RMRCStandIn:1.0.0" rts:instanceName="RMRCStandIn0" xsi:type="rtsExt:target_port_ext" rts:portName="RMRCStandIn0.Th">
            <rtsExt:Properties rtsExt:name="COMPONENT_PATH_ID" rtsExt:value="127.0.0.1:2809/RMRCStandIn0.rtc"/>
        </rts:targetDataPort>
        <rtsExt:Properties rtsExt:name="dataport.data_type" rtsExt:value="IDL:RTC/TimedDoubleSeq:1.0"/>
        <rtsExt:Properties rtsExt:name="dataport.dataflow_type" rtsExt:value="push"/>
        <rtsExt:Properties rtsExt:name="dataport.interface_type" rtsExt:value="corba_cdr"/>
        <rtsExt:Properties rtsExt:name="dataport.subscription_type" rtsExt:value="new"/>
    </rts:DataPortConnectors>
    <rts:DataPortConnectors xsi:type="rtsExt:dataport_connector_ext" rts:connectorId="ThPos_ThPos" rts:name="ThPosThPos" rts:dataType="IDL:RTC/TimedDoubleSeq:1.0" rts:interfaceType="corba_cdr" rts:dataflowType="push" rts:subscriptionType="new">
        <rts:sourceDataPort rts:componentId="RTC:rh-handctrlwrapper:Simulator:RHUnitSim:1.0.0" rts:instanceName="RHUnitSim0" xsi:type="rtsExt:target_port_ext" rts:portName="RHUnitSim0.ThPos">
            <rtsExt:Properties rtsExt:name="COMPONENT_PATH_ID" rtsExt:value="127.0.0.1:2809/RHUnitSim0.rtc"/>
        </rts:sourceDataPort>
        <rts:targetDataPort rts:componentId="RTC:rh-handctrlwrapper:Manipulator:RH_HandCtrlWrapper:1.0.0" rts:instanceName="RH_HandCtrlWrapper0" xsi:type="rtsExt:target_port_ext" rts:portName="RH_HandCtrlWrapper0.ThPos">
            <rtsExt:Properties rtsExt:name="COMPONENT_PATH_ID" rtsExt:value="127.0.0.1:2809/RH_HandCtrlWrapper0.rtc"/>
        </rts:targetDataPort>
        <rtsExt:Properties rtsExt:name="dataport.data_type" rtsExt:value="IDL:RTC/TimedDoubleSeq:1.0"/>
        <rtsExt:Properties rtsExt:name="dataport.dataflow_type" rtsExt:value="push"/>
        <rtsExt:Properties rtsExt:name="dataport.interface_type" rtsExt:value="corba_cdr"/>
        <rtsExt:Properties rtsExt:name="dataport.subscription_type" rtsExt:value="new"/>
    </rts:DataPortConnectors>
    <rts:DataPortConnectors xsi:type="rtsExt:dataport_connector_ext" rts:connectorId="JointGripVel_JointGripVel" rts:name="JointGripVelJointGripVel" rts:dataType="IDL:RTC/TimedDoubleSeq:1.0" rts:interfaceType="corba_cdr" rts:dataflowType="push" rts:subscriptionType="new">
        <rts:sourceDataPort rts:componentId="RTC:rh-handctrlwrapper:Manipulator:RH_HandCtrlWrapper:1.0.0" rts:instanceName="RH_HandCtrlWrapper0" xsi:type="rtsExt:target_port_ext" rts:portName="RH_HandCtrlWrapper0.JointGripVel">
            <rtsExt:Properties rtsExt:name="COMPONENT_PATH_ID" rtsExt:value="127.0.0.1:2809/RH_HandCtrlWrapper0.rtc"/>
        </rts:sourceDataPort>
        <rts:targetDataPort rts:componentId="RTC:rh-handctrlwrapper:Simulator:RHUnitSim:1.0.0" rts:instanceName="RHUnitSim0" xsi:type="rtsExt:target_port_ext" rts:portName="RHUnitSim0.JointGripVel">
            <rtsExt:Properties rtsExt:name="COMPONENT_PATH_ID" rtsExt:value="127.0.0.1:2809/RHUnitSim0.rtc"/>
        </rts:targetDataPort>
        <rtsExt:Properties rtsExt:name="dataport.data_type" rtsExt:value="IDL:RTC/TimedDoubleSeq:1.0"/>
        <rtsExt:Properties rtsExt:name="dataport.dataflow_type" rtsExt:value="push"/>
        <rtsExt:Properties rtsExt:name="dataport.interface_type" rtsExt:value="corba_cdr"/>
        <rtsExt:Properties rtsExt:name="dataport.subscription_type" rtsExt:value="new"/>
    </rts:DataPortConnectors>
</rts:RtsProfile>
